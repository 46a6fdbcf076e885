<fcd-export>
    <timestep time="0.00">
        <vehicle id="a" speed="1.00" slope="0" acceleration="0"/>
    </timestep>
    <timestep time="1.00">
        <vehicle id="a" speed="-0.50" slope="0" acceleration="-1.5"/>
    </timestep>
</fcd-export>
