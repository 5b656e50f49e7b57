<!-- The sampling-pattern study's scene (kiln bench samplers): a rectangular
     area light over a diffuse plane with a square occluder between them, so
     the plane shows a fully lit region, an umbra and a wide penumbra. The
     occluder is in view, the light is not. Direct
     lighting only (max_depth 2) and light sampling only (nee). -->
<scene version="3.0.0">
	<default name="spp" value="64"/>
	<default name="resx" value="64"/>
	<default name="resy" value="64"/>

	<integrator type="nee">
		<integer name="max_depth" value="2"/>
	</integrator>

	<sensor type="perspective">
		<float name="fov" value="40"/>
		<transform name="to_world">
			<lookat origin="1.2, 0, 6" target="1.2, 0, 0" up="0, 1, 0"/>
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

	<shape type="rectangle" id="plane">
		<transform name="to_world">
			<scale value="3"/>
		</transform>
		<bsdf type="diffuse">
			<rgb name="reflectance" value="0.7"/>
		</bsdf>
	</shape>

	<shape type="rectangle" id="occluder">
		<transform name="to_world">
			<scale value="0.5"/>
			<rotate z="1" angle="20"/>
			<translate x="1.9" y="0.1" z="1.4"/>
		</transform>
		<bsdf type="twosided">
			<bsdf type="diffuse">
				<rgb name="reflectance" value="0"/>
			</bsdf>
		</bsdf>
	</shape>

	<shape type="rectangle" id="light">
		<transform name="to_world">
			<scale x="0.8" y="0.5"/>
			<rotate x="1" angle="180"/>
			<rotate y="1" angle="-25"/>
			<translate x="2.7" y="0" z="3"/>
		</transform>
		<bsdf type="diffuse">
			<rgb name="reflectance" value="0"/>
		</bsdf>
		<emitter type="area">
			<rgb name="radiance" value="12"/>
		</emitter>
	</shape>
</scene>
