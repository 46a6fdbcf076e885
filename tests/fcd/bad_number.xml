<fcd-export>
    <timestep time="0.00">
        <vehicle id="a" speed="1.00" slope="0"/>
        <vehicle id="b" speed="3.00" slope="0"/>
    </timestep>
    <timestep time="1.00">
        <vehicle id="a" speed="2.00" slope="0"/>
    </timestep>
    <timestep time="2.00">
        <vehicle id="a" speed="abc" slope="0"/>
        <vehicle id="c" speed="2.00" slope="nan"/>
        <vehicle id="d" speed="2.00" slope="95"/>
    </timestep>
</fcd-export>
