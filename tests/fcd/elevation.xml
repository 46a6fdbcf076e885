<fcd-export>
    <timestep time="10.0">
        <vehicle id="v" x="0" y="0" z="100.25" speed="12.5" type="bus"/>
    </timestep>
    <timestep time="10.5">
        <vehicle id="v" x="6" y="0" z="100.50" speed="12.6" type="bus"/>
    </timestep>
</fcd-export>
