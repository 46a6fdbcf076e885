<battery-export>
    <timestep time="0.00">
        <vehicle id="a" energyConsumed="0.00"/>
    </timestep>
</battery-export>
