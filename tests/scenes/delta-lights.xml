<!-- A point light, a spot aimed at a wall and a directional light arriving
     at an angle over an open corner (floor and two walls) with a diffuse and
     a rough metal sphere: every delta emitter, for path-vs-bdpt agreement
     (tests/test_bdpt.cpp). -->
<scene version="3.0.0">
  <default name="resx" value="16"/>
  <default name="resy" value="16"/>
  <integrator type="path"><integer name="max_depth" value="6"/></integrator>
  <sensor type="perspective">
    <float name="fov" value="50"/>
    <transform name="to_world"><lookat origin="1.5, -3.5, 1.8" target="0, 0, 0.6" up="0, 0, 1"/></transform>
    <film type="hdrfilm"><integer name="width" value="$resx"/><integer name="height" value="$resy"/>
      <rfilter type="box"/></film>
  </sensor>
  <bsdf type="diffuse" id="white"><rgb name="reflectance" value="0.7"/></bsdf>
  <shape type="rectangle">
    <transform name="to_world"><scale value="2"/></transform>
    <ref id="white"/>
  </shape>
  <shape type="rectangle">
    <transform name="to_world"><scale value="2"/><rotate x="1" angle="90"/><translate y="2" z="2"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0.6, 0.3, 0.2"/></bsdf>
  </shape>
  <shape type="rectangle">
    <transform name="to_world"><scale value="2"/><rotate y="1" angle="90"/><translate x="-2" z="2"/></transform>
    <ref id="white"/>
  </shape>
  <shape type="sphere">
    <point name="center" x="-0.6" y="0.3" z="0.5"/><float name="radius" value="0.5"/>
    <bsdf type="roughconductor"><string name="distribution" value="ggx"/><float name="alpha" value="0.25"/></bsdf>
  </shape>
  <shape type="sphere">
    <point name="center" x="0.7" y="-0.2" z="0.4"/><float name="radius" value="0.4"/>
    <ref id="white"/>
  </shape>
  <emitter type="point">
    <point name="position" x="0.6" y="-0.6" z="1.8"/>
    <rgb name="intensity" value="2, 2, 1.6"/>
  </emitter>
  <emitter type="spot">
    <transform name="to_world"><lookat origin="1.5, -1, 1.2" target="-0.5, 2, 0.8" up="0, 0, 1"/></transform>
    <float name="cutoff_angle" value="25"/><float name="beam_width" value="12"/>
    <rgb name="intensity" value="12, 20, 32"/>
  </emitter>
  <emitter type="directional">
    <vector name="direction" x="-1" y="1" z="-2"/>
    <rgb name="irradiance" value="0.8, 0.7, 0.5"/>
  </emitter>
</scene>
