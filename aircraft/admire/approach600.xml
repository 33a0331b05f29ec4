<?xml version="1.0"?>
<!--
  approach600: initial conditions of the approach case, 600 m ISA, 95 m/s true
  airspeed, level (gamma 0), wings level, nominal mass (9100 kg), engine running.
  alpha is the starting guess (dlc.trim, canard 0, gear down: 6.968 deg); the
  script scripts/approach_doublet.xml trims with JSBSim's own trim from here.
  Written by hand (fcs helper); see docs/fcs.md.
-->
<initialize name="approach600">
  <altitude unit="FT"> 1968.504 </altitude>   <!-- 600 m above sea level -->
  <elevation unit="FT"> 0.0 </elevation>
  <vt unit="FT/SEC"> 311.680 </vt>            <!-- 95 m/s -->
  <alpha unit="DEG"> 6.968 </alpha>
  <gamma unit="DEG"> 0.0 </gamma>
  <beta unit="DEG"> 0.0 </beta>
  <phi unit="DEG"> 0.0 </phi>
  <psi unit="DEG"> 0.0 </psi>
  <latitude unit="DEG"> 0.0 </latitude>
  <longitude unit="DEG"> 0.0 </longitude>
  <running> -1 </running>
</initialize>
