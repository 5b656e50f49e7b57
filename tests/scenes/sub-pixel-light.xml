<!-- A light of radiance 3000, far smaller than a pixel, in front of a dim
     diffuse wall lit by a second, larger light. -->
<scene version="3.0.0">
  <sensor type="perspective">
    <float name="fov" value="40"/>
    <transform name="to_world"><lookat origin="0, 0, 4" target="0, 0, 0" up="0, 1, 0"/></transform>
    <film type="hdrfilm"><integer name="width" value="32"/><integer name="height" value="32"/>
      <rfilter type="box"/></film>
  </sensor>
  <shape type="rectangle">
    <transform name="to_world"><scale x="3" y="3"/><translate z="-1"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0.3"/></bsdf>
  </shape>
  <shape type="sphere">
    <point name="center" x="0.0" y="0.0" z="0"/><float name="radius" value="0.012"/>
    <bsdf type="diffuse"><rgb name="reflectance" value="0"/></bsdf>
    <emitter type="area"><rgb name="radiance" value="3000"/></emitter>
  </shape>
  <shape type="rectangle">
    <transform name="to_world"><scale x="0.3" y="0.3"/><rotate x="1" angle="180"/>
      <translate y="2" z="1"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0"/></bsdf>
    <emitter type="area"><rgb name="radiance" value="5"/></emitter>
  </shape>
</scene>
