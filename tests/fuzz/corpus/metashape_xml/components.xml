<?xml version="1.0" encoding="UTF-8"?>
<document version="2.0.0">
  <chunk label="Chunk 1" enabled="true">
    <sensors next_id="1">
      <sensor id="0" label="Canon EOS 5DS R" type="frame">
        <resolution width="8688" height="5792"/>
        <calibration type="frame" class="adjusted">
          <resolution width="8688" height="5792"/>
          <f>5998.25</f><cx>5.33</cx><cy>-18.12</cy>
          <k1>-0.107</k1><k2>0.103</k2><k3>-0.0134</k3><p1>-0.000196</p1><p2>0.00046</p2>
        </calibration>
      </sensor>
    </sensors>
    <components next_id="1" active_id="0"><component id="0"><transform><rotation>1 0 0 0 1 0 0 0 1</rotation><translation>0 0 1</translation><scale>2</scale></transform></component></components>
    <cameras next_id="3">
      <camera id="1" sensor_id="0" component_id="0" label="photo_1">
        <transform>0.789 -0.292 -0.540 -6.48 -0.244 -0.956 0.162 -0.217 -0.564 0.004 -0.826 0.201 0 0 0 1</transform>
      </camera>
      <camera id="2" sensor_id="0" component_id="0" label="photo_2"/>
    </cameras>
    <transform>
      <rotation locked="false">0 -1 0 1 0 0 0 0 1</rotation>
      <translation locked="false">-4.44 4.29 -0.38</translation>
      <scale locked="true">0.5</scale>
    </transform>
  </chunk>
</document>
