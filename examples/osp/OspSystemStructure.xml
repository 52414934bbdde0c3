<?xml version="1.0" encoding="utf-8"?>
<!--
  Vehicle.fmu + WheelRail.fmu (one wheelset with its primary suspension and track, under
  the share of a Manchester benchmark vehicle) as an OSP system structure (OSP-IS 0.1,
  read by libcosim: CosimExecution.from_osp_config_file in libcosimpy, or the cosim CLI).
  Interface: docs/coupling.md, section 2; this file: docs/coupling.md, section 7.

  Sources are URIs relative to this file: the FMUs that "cargo fmu" and
  "cargo fmu (dash dash)vehicle" write to target/fmu/ (XML comments cannot hold a double
  dash). examples/cosim_libcosim.py writes a copy with other sources when WHEELRAIL_FMU /
  VEHICLE_FMU point elsewhere.

  Algorithm: libcosim's fixed step, Jacobi with zero-order hold, H = 2e-4 s.

  Initial values: WheelRail in coupled mode (coupling.mode = 1) with RK4 at 1e-5 s inside
  (the monolithic reference's step; the FMU's default step is automatic), and the coupled rest
  position, the bogie's upper ends z (m) at which WheelRail's suspension forces hold the
  vehicle at rest (the fixed point of docs/coupling.md, section 3, which libcosim cannot
  run itself; computed by rest_position in examples/cosim_fmpy.py for the default
  parameters). tests/python/test_coupling.py checks that these numbers are still the fixed
  point of the packaged FMUs; examples/cosim_libcosim.py with the write-rest option rewrites
  them after a parameter change.
-->
<OspSystemStructure xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure" version="0.1">
    <StartTime>0.0</StartTime>
    <BaseStepSize>0.0002</BaseStepSize>
    <Algorithm>fixedStep</Algorithm>
    <Simulators>
        <Simulator name="vehicle" source="../../target/fmu/Vehicle.fmu">
            <InitialValues>
                <InitialValue variable="init.bogie.left.z"><Real value="-0.04016606318818307"/></InitialValue>
                <InitialValue variable="init.bogie.right.z"><Real value="-0.04014944922631317"/></InitialValue>
            </InitialValues>
        </Simulator>
        <Simulator name="wheelrail" source="../../target/fmu/WheelRail.fmu">
            <InitialValues>
                <InitialValue variable="coupling.mode"><Integer value="1"/></InitialValue>
                <InitialValue variable="solver.rk4_step"><Real value="1e-05"/></InitialValue>
                <InitialValue variable="bogie.left.z"><Real value="-0.04016606318818307"/></InitialValue>
                <InitialValue variable="bogie.right.z"><Real value="-0.04014944922631317"/></InitialValue>
                <InitialValue variable="bogie.left.v"><Real value="0.0"/></InitialValue>
                <InitialValue variable="bogie.right.v"><Real value="0.0"/></InitialValue>
            </InitialValues>
        </Simulator>
    </Simulators>
    <Connections>
        <!-- Vehicle -> WheelRail: the upper ends of the primary suspension (m, m/s, up +). -->
        <VariableConnection>
            <Variable simulator="vehicle" name="bogie.left.z"/>
            <Variable simulator="wheelrail" name="bogie.left.z"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="vehicle" name="bogie.right.z"/>
            <Variable simulator="wheelrail" name="bogie.right.z"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="vehicle" name="bogie.left.v"/>
            <Variable simulator="wheelrail" name="bogie.left.v"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="vehicle" name="bogie.right.v"/>
            <Variable simulator="wheelrail" name="bogie.right.v"/>
        </VariableConnection>
        <!-- WheelRail -> Vehicle: primary suspension force on the bogie frame (N, up +). -->
        <VariableConnection>
            <Variable simulator="wheelrail" name="suspension.left.F"/>
            <Variable simulator="vehicle" name="suspension.left.F"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="wheelrail" name="suspension.right.F"/>
            <Variable simulator="vehicle" name="suspension.right.F"/>
        </VariableConnection>
    </Connections>
</OspSystemStructure>
