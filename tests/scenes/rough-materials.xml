<!-- A rough glass sphere, a rough plastic floor and a thin glass pane under
     a rectangular light: every Mitsuba 3 BSDF that transmits without a
     delta lobe, for path-vs-bdpt agreement (tests/test_bdpt.cpp). -->
<scene version="3.0.0">
  <default name="resx" value="16"/>
  <default name="resy" value="16"/>
  <integrator type="path"><integer name="max_depth" value="8"/></integrator>
  <sensor type="perspective">
    <float name="fov" value="45"/>
    <transform name="to_world"><lookat origin="0, -3.5, 1.6" target="0, 0, 0.5" up="0, 0, 1"/></transform>
    <film type="hdrfilm"><integer name="width" value="$resx"/><integer name="height" value="$resy"/>
      <rfilter type="box"/></film>
  </sensor>
  <shape type="rectangle">
    <transform name="to_world"><scale value="3"/></transform>
    <bsdf type="roughplastic">
      <string name="distribution" value="ggx"/><float name="alpha" value="0.2"/>
      <rgb name="diffuse_reflectance" value="0.6, 0.5, 0.3"/><boolean name="nonlinear" value="true"/>
    </bsdf>
  </shape>
  <shape type="sphere">
    <point name="center" x="-0.3" y="0" z="0.6"/><float name="radius" value="0.6"/>
    <bsdf type="roughdielectric"><string name="distribution" value="ggx"/><float name="alpha" value="0.3"/></bsdf>
  </shape>
  <shape type="rectangle">
    <transform name="to_world"><scale x="0.4" y="0.6"/><rotate y="1" angle="90"/><translate x="0.8" y="-0.3" z="0.6"/></transform>
    <bsdf type="thindielectric"/>
  </shape>
  <shape type="rectangle">
    <transform name="to_world"><scale value="0.8"/><rotate x="1" angle="180"/><translate x="0.5" z="3"/></transform>
    <emitter type="area"><rgb name="radiance" value="8"/></emitter>
  </shape>
</scene>
