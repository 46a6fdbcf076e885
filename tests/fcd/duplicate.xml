<fcd-export>
    <timestep time="0.00">
        <vehicle id="a" speed="1.00" slope="0"/>
        <vehicle id="a" speed="1.00" slope="0"/>
    </timestep>
</fcd-export>
