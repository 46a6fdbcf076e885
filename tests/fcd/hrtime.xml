<fcd-export>
    <timestep time="00:59:59.50">
        <vehicle id="a" speed="10" slope="0" type="t"/>
    </timestep>
    <timestep time="01:00:00.50">
        <vehicle id="a" speed="10.5" slope="0" type="t"/>
    </timestep>
    <timestep time="1:00:00:00">
        <vehicle id="a" speed="11" slope="0" type="t"/>
    </timestep>
</fcd-export>
