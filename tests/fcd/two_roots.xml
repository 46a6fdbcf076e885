<fcd-export>
  <timestep time="0"><vehicle id="a" speed="1"/></timestep>
</fcd-export>
<fcd-export/>
