<!-- Kiln's own Cornell box: a 2x2x2 room open towards the camera, a red left
     wall, a green right wall, two rotated boxes and a small ceiling light.
     Built from Mitsuba 3 primitives with translate/rotate/scale so that the
     scene exercises the transform stack; render with
       kiln render data/cornell-box.xml -o out/cornell.exr --png out/cornell.png -->
<scene version="3.0.0">
	<default name="integrator" value="path"/>
	<default name="spp" value="64"/>
	<default name="resx" value="256"/>
	<default name="resy" value="256"/>
	<default name="max_depth" value="-1"/>

	<integrator type="$integrator">
		<integer name="max_depth" value="$max_depth"/>
	</integrator>

	<sensor type="perspective">
		<float name="fov" value="39.3"/>
		<transform name="to_world">
			<lookat origin="0, 1, 3.75" target="0, 1, 0" up="0, 1, 0"/>
		</transform>
		<sampler type="independent">
			<integer name="sample_count" value="$spp"/>
		</sampler>
		<film type="hdrfilm">
			<integer name="width" value="$resx"/>
			<integer name="height" value="$resy"/>
			<rfilter type="box"/>
		</film>
	</sensor>

	<bsdf type="twosided" id="white">
		<bsdf type="diffuse">
			<rgb name="reflectance" value="0.73, 0.71, 0.68"/>
		</bsdf>
	</bsdf>
	<bsdf type="twosided" id="red">
		<bsdf type="diffuse">
			<rgb name="reflectance" value="0.61, 0.06, 0.05"/>
		</bsdf>
	</bsdf>
	<bsdf type="twosided" id="green">
		<bsdf type="diffuse">
			<rgb name="reflectance" value="0.12, 0.46, 0.09"/>
		</bsdf>
	</bsdf>
	<bsdf type="diffuse" id="black">
		<rgb name="reflectance" value="0"/>
	</bsdf>

	<shape type="rectangle" id="floor">
		<transform name="to_world">
			<rotate x="1" angle="-90"/>
		</transform>
		<ref id="white"/>
	</shape>
	<shape type="rectangle" id="ceiling">
		<transform name="to_world">
			<rotate x="1" angle="90"/>
			<translate y="2"/>
		</transform>
		<ref id="white"/>
	</shape>
	<shape type="rectangle" id="back">
		<transform name="to_world">
			<translate value="0 1 -1"/>
		</transform>
		<ref id="white"/>
	</shape>
	<shape type="rectangle" id="left">
		<transform name="to_world">
			<rotate y="1" angle="90"/>
			<translate x="-1" y="1"/>
		</transform>
		<ref id="red"/>
	</shape>
	<shape type="rectangle" id="right">
		<transform name="to_world">
			<rotate y="1" angle="-90"/>
			<translate x="1" y="1"/>
		</transform>
		<ref id="green"/>
	</shape>
	<shape type="cube" id="tall-box">
		<transform name="to_world">
			<scale x="0.3" y="0.6" z="0.3"/>
			<rotate y="1" angle="17"/>
			<translate x="-0.35" y="0.6" z="-0.3"/>
		</transform>
		<ref id="white"/>
	</shape>
	<shape type="cube" id="short-box">
		<transform name="to_world">
			<scale value="0.3"/>
			<rotate y="1" angle="-17"/>
			<translate x="0.35" y="0.3" z="0.35"/>
		</transform>
		<ref id="white"/>
	</shape>
	<shape type="rectangle" id="light">
		<transform name="to_world">
			<scale x="0.24" y="0.19"/>
			<rotate x="1" angle="90"/>
			<translate y="1.98"/>
		</transform>
		<ref id="black"/>
		<emitter type="area">
			<rgb name="radiance" value="17, 12, 4"/>
		</emitter>
	</shape>
</scene>
