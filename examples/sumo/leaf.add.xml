<?xml version="1.0" encoding="UTF-8"?>
<!-- The Nissan LEAF 2011 of models/leaf2011.ini (Maia et al. 2015, Table 2)
     as a SUMO 1.15 vehicle type with a battery device.  SUMO's energy model
     ("Energy/unknown", see README.md) takes the road-load parameters one for
     one; its two constant efficiencies stand in for evsim's powertrain.
     Parameter names are SUMO 1.15's (later versions rename vehicleMass to
     the vType attribute mass and internalMomentOfInertia to rotatingMass). -->
<additional>
    <vType id="leaf" vClass="passenger" emissionClass="Energy/unknown"
           length="4.45" accel="2.6" decel="4.5" sigma="0.5" maxSpeed="40.3">
        <param key="has.battery.device" value="true"/>
        <!-- m_v, mass with load (Table 2a) -->
        <param key="vehicleMass" value="1761"/>
        <!-- m_I of evsim's eq 2, m_c (0.04 + 0.0025 G^2) = 1521 (0.04 + 0.0025 7.937^2):
             SUMO 1.15 adds 0.5 I (v^2 - v0^2), so I is an equivalent mass in kg -->
        <param key="internalMomentOfInertia" value="300.4"/>
        <param key="frontSurfaceArea" value="2.29"/>
        <param key="airDragCoefficient" value="0.28"/>
        <param key="rollDragCoefficient" value="0.007"/>
        <!-- evsim has no cornering loss: off -->
        <param key="radialDragCoefficient" value="0"/>
        <!-- P_acc (Table 2a) -->
        <param key="constantPowerIntake" value="269"/>
        <!-- eta_t eta_m = 0.83 x 0.90: the transmission (Table 2a) times the
             middle of the motor's [85 %, 95 %] (section 5.1); SUMO has no
             motor map and no battery resistance, so both directions use it -->
        <param key="propulsionEfficiency" value="0.747"/>
        <param key="recuperationEfficiency" value="0.747"/>
        <!-- 65 Ah x 370 V nominal: 24 kWh, starting at evsim's default 90 % SOC -->
        <param key="maximumBatteryCapacity" value="24000"/>
        <param key="actualBatteryCapacity" value="21600"/>
    </vType>
</additional>
