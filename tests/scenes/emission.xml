<!-- For the emission AOV: a diffuse wall filling the view, a light facing the
     camera in its upper half, a mirror sphere in the middle that shows the
     light's image, and a rough sphere on the left whose highlight is shading,
     not emission. The bottom rows see the wall alone. -->
<scene version="3.0.0">
  <default name="res" value="32"/>
  <integrator type="path"><integer name="max_depth" value="5"/></integrator>
  <sensor type="perspective">
    <float name="fov" value="50"/>
    <transform name="to_world"><lookat origin="0, 1, 4" target="0, 1, 0" up="0, 1, 0"/></transform>
    <film type="hdrfilm"><integer name="width" value="$res"/><integer name="height" value="$res"/>
      <rfilter type="box"/></film>
  </sensor>
  <shape type="rectangle">
    <transform name="to_world"><scale x="4" y="4"/><translate y="1" z="-1"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0.5"/></bsdf>
  </shape>
  <shape type="rectangle">
    <transform name="to_world"><scale x="0.4" y="0.2"/><translate y="2.2" z="-0.5"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0"/></bsdf>
    <emitter type="area"><rgb name="radiance" value="20"/></emitter>
  </shape>
  <shape type="sphere">
    <point name="center" x="0.3" y="1.1" z="0"/><float name="radius" value="0.45"/>
    <bsdf type="conductor"/>
  </shape>
  <shape type="sphere">
    <point name="center" x="-0.9" y="1.0" z="0"/><float name="radius" value="0.3"/>
    <bsdf type="roughconductor"><float name="alpha" value="0.3"/></bsdf>
  </shape>
</scene>
