<fcd-export>
    <timestep time="0"><vehicle id="v" speed="1"/></timestep>
    <timestep time="1"><vehicle id="v" speed="2"/></timestep>
</fcd-export>
