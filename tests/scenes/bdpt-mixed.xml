<!-- A box with a diffuse floor, a rough metal wall, a glass sphere (delta
     lobes), a rectangular light and a spherical one (whose NEE samples a
     visible cone, not its area). -->
<scene version="3.0.0">
  <sensor type="perspective">
    <float name="fov" value="60"/>
    <transform name="to_world"><lookat origin="0, -3, 1" target="0, 0, 0.8" up="0, 0, 1"/></transform>
    <film type="hdrfilm"><integer name="width" value="16"/><integer name="height" value="12"/></film>
  </sensor>
  <shape type="rectangle">
    <transform name="to_world"><scale x="3" y="3"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0.6"/></bsdf>
  </shape>
  <shape type="rectangle">
    <transform name="to_world"><scale x="3" y="2"/><rotate x="1" angle="90"/><translate y="2" z="1"/></transform>
    <bsdf type="roughconductor"><float name="alpha" value="0.2"/></bsdf>
  </shape>
  <shape type="sphere">
    <point name="center" x="0.5" y="0.5" z="0.5"/><float name="radius" value="0.4"/>
    <bsdf type="dielectric"/>
  </shape>
  <shape type="rectangle">
    <transform name="to_world"><scale x="0.5" y="0.5"/><rotate x="1" angle="180"/><translate z="2.5"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0"/></bsdf>
    <emitter type="area"><rgb name="radiance" value="10"/></emitter>
  </shape>
  <shape type="sphere">
    <point name="center" x="-0.9" y="0.6" z="1.3"/><float name="radius" value="0.2"/>
    <emitter type="area"><rgb name="radiance" value="20"/></emitter>
  </shape>
</scene>
