<!-- For the filters' consistency: a dim diffuse wall lit by a soft light, a
     light of radiance 3000 far smaller than a pixel in front of it, and a
     glossy sphere (alpha 0.05, above the near-specular bound, so its
     highlight is filtered) showing a small bright light as a sharp highlight. -->
<scene version="3.0.0">
  <default name="res" value="64"/>
  <integrator type="path"><integer name="max_depth" value="4"/></integrator>
  <sensor type="perspective">
    <float name="fov" value="40"/>
    <transform name="to_world"><lookat origin="0, 0, 4" target="0, 0, 0" up="0, 1, 0"/></transform>
    <film type="hdrfilm"><integer name="width" value="$res"/><integer name="height" value="$res"/>
      <rfilter type="box"/></film>
  </sensor>
  <shape type="rectangle">
    <transform name="to_world"><scale x="3" y="3"/><translate z="-1"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0.3"/></bsdf>
  </shape>
  <shape type="sphere">
    <point name="center" x="-0.5" y="0.4" z="0"/><float name="radius" value="0.012"/>
    <bsdf type="diffuse"><rgb name="reflectance" value="0"/></bsdf>
    <emitter type="area"><rgb name="radiance" value="3000"/></emitter>
  </shape>
  <shape type="sphere">
    <point name="center" x="0.45" y="-0.3" z="0"/><float name="radius" value="0.5"/>
    <bsdf type="roughconductor"><float name="alpha" value="0.05"/></bsdf>
  </shape>
  <shape type="sphere">
    <point name="center" x="2" y="1.5" z="3"/><float name="radius" value="0.08"/>
    <bsdf type="diffuse"><rgb name="reflectance" value="0"/></bsdf>
    <emitter type="area"><rgb name="radiance" value="400"/></emitter>
  </shape>
  <shape type="rectangle">
    <transform name="to_world"><scale x="0.4" y="0.4"/><rotate x="1" angle="90"/>
      <translate y="2" z="0.5"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0"/></bsdf>
    <emitter type="area"><rgb name="radiance" value="30"/></emitter>
  </shape>
</scene>
