<?xml version="1.0" encoding="UTF-8"?>
<!-- A vehicle that leaves and comes back is two trips; a pedestrian is not a
     vehicle; 'ev0' is still driving when the file ends. -->
<fcd-export>
    <timestep time="0.00">
        <vehicle id="ev0" x="5.10" y="-1.60" angle="90.00" type="leaf" speed="0.00" pos="5.10" lane="A0B0_0" slope="0.00" acceleration="0.00"/>
    </timestep>
    <timestep time="1.00">
        <vehicle id="ev0" x="7.00" y="-1.60" angle="90.00" type="leaf" speed="1.90" pos="7.00" lane="A0B0_0" slope="1.00" acceleration="1.90"/>
        <vehicle id="ev1" x="95.10" y="-1.60" angle="90.00" type="leaf" speed="10.00" pos="95.10" lane="A0B0_0" slope="-2.00" acceleration="-0.50"/>
        <person id="p0" x="10.00" y="3.00" angle="0.00" speed="1.20" pos="3.00" edge="A0B0" slope="0.00"/>
    </timestep>
    <timestep time="2.00">
        <vehicle id="ev0" x="11.00" y="-1.60" angle="90.00" type="leaf" speed="4.00" pos="11.00" lane="A0B0_0" slope="1.00" acceleration="2.10"/>
