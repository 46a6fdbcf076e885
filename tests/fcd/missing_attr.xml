<fcd-export>
    <timestep time="0.00">
        <vehicle id="a" speed="1.00" slope="0" acceleration="0"/>
        <vehicle id="b" speed="1.00" slope="0"/>
        <vehicle speed="1.00" slope="0" acceleration="0"/>
        <vehicle id="c" slope="0" acceleration="0" z="3"/>
    </timestep>
</fcd-export>
