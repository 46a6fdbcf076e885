<fcd-export>
    <timestep time="0.00">
        <vehicle id="a" speed="1.00" slope="0"/>
    </timestep>
    <timestep time="1.00">
        <vehicle id="a" speed="1.00" slope="0"/>
    </timestep>
    <timestep time="0.50">
        <vehicle id="a" speed="1.00" slope="0"/>
    </timestep>
    <timestep time="1.00">
        <vehicle id="a" speed="1.00" slope="0"/>
    </timestep>
    <timestep>
    </timestep>
    <timestep time="soon">
    </timestep>
</fcd-export>
