<fcd-export>
    <vehicle id="a" speed="1.00"/>
</fcd-export>
