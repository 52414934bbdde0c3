<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="WheelRail" guid="{242ea9b7-3bab-b369-98a5-47b31623f94f}" description="Vertical/roll dynamics of one wheelset on a curved ballasted track with Hertz normal contact and Kalker creep forces (Otero Yugat et al. 2009, corrected)" author="WheelRail team" version="0.1.0" generationTool="wheelrail 0.1.0 (Rust)" variableNamingConvention="structured" numberOfEventIndicators="2">
  <ModelExchange modelIdentifier="WheelRail" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="WheelRail" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="1" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="N/m1.5"/>
    <Unit name="Pa">
      <BaseUnit kg="1" m="-1" s="-2"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
    </Unit>
    <Unit name="rad/s2">
      <BaseUnit s="-2" rad="1"/>
    </Unit>
    <Unit name="1/m">
      <BaseUnit m="-1"/>
    </Unit>
    <Unit name="m/N(1/3)"/>
    <Unit name="m2">
      <BaseUnit m="2"/>
    </Unit>
    <Unit name="m4">
      <BaseUnit m="4"/>
    </Unit>
    <Unit name="kg/m3">
      <BaseUnit kg="1" m="-3"/>
    </Unit>
    <Unit name="Hz">
      <BaseUnit s="-1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Log all events"/>
    <Category name="logSingularLinearSystems" description="Log the solution of linear systems of equations if the solution is singular"/>
    <Category name="logNonlinearSystems" description="Log the solution of nonlinear systems of equations"/>
    <Category name="logDynamicStateSelection" description="Log the dynamic selection of states"/>
    <Category name="logStatusWarning" description="Log messages with fmi2Warning status"/>
    <Category name="logStatusDiscard" description="Log messages with fmi2Discard status"/>
    <Category name="logStatusError" description="Log messages with fmi2Error status"/>
    <Category name="logStatusFatal" description="Log messages with fmi2Fatal status"/>
    <Category name="logStatusPending" description="Log messages with fmi2Pending status"/>
    <Category name="logAll" description="Log all messages"/>
    <Category name="logContact" description="Loss and recovery of wheel-rail contact"/>
    <Category name="logParameters" description="Parameter validation and the derived quantities at initialization"/>
    <Category name="logSolver" description="Integrator statistics per step"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="0.5" tolerance="1e-6" stepSize="0.0001"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="vehicle.speed" valueReference="1" description="Forward speed v (seed: v). Tunable: may change between steps; the distance rolled stays continuous. The creep damping of the roll grows as 1/v: the RK4 stability constraint (see solver.rk4_step) bounds the speed from below for a fixed step (0.013 m/s at 1e-5 s, 0.16 m/s at 1.25e-4 s); the automatic step (the default) is chosen again for the new speed before the next step." causality="parameter" variability="tunable" initial="exact">
      <Real unit="m/s" min="0.1" max="40" start="13.88888888888889"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="vehicle.coach_mass" valueReference="2" description="Coach mass M_c (seed Table 1); a wheelset carries M_c/4." causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0" max="1000000" start="48000"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="vehicle.cg_height" valueReference="3" description="Height of the coach&apos;s centre of gravity above the rail (quasi-static load transfer in the curve)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="5" start="1.5"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="vehicle.static_load_mode" valueReference="4" description="0: static loads F_A, F_B from the coach with the curve&apos;s load transfer; 1: given by vehicle.static_load.left/right." causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="1" start="0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="vehicle.static_load.left" valueReference="5" description="Static load F_A on the left suspension when static_load_mode = 1 (seed: F_A), downward positive. Lift-off constraint: the static equilibrium must keep both wheels on the rails; loads that lift a wheel off are refused at initialization." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" min="-10000000" max="10000000" start="0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="vehicle.static_load.right" valueReference="6" description="Static load F_B on the right suspension when static_load_mode = 1 (seed: F_B), downward positive. Lift-off constraint as for vehicle.static_load.left." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" min="-10000000" max="10000000" start="0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="wheelset.mass" valueReference="10" description="Wheelset mass: 2 x the seed&apos;s M_w = 600 kg, which each per-wheel equation carries (docs/model.md, section 7)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="1" max="100000" start="1200"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="wheelset.roll_inertia" valueReference="11" description="Wheelset roll inertia I_wx (seed Table 1)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" min="100" max="100000" start="915"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="geometry.a0" valueReference="20" description="Half distance a_0 between the rolling circles (seed Table 1); sets the cant angle asin(cant/2a0)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.5" max="2" start="0.75"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="geometry.d_s" valueReference="21" description="Half distance d_s between the primary suspensions (seed Table 1)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.1" max="3" start="1.21"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="geometry.d_c" valueReference="22" description="Distance d_c between the contact points (seed Table 1); contacts at +-d_c/2." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.1" max="3" start="1.51"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="geometry.d_b" valueReference="23" description="Half distance d_b between the ballast supports (seed Table 1)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.05" max="3" start="0.5"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="geometry.d_r" valueReference="24" description="Half distance d_r between the rail seats (seed Table 1)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.05" max="3" start="0.76"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="geometry.b_s" valueReference="25" description="Sleeper height b_s (seed Table 1, fig. 3). Documented only: no equation uses it." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.01" max="1" start="0.14"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="material.young_modulus" valueReference="30" description="Young&apos;s modulus E of wheel and rail (seed Table 1). With G it must give Poisson&apos;s ratio E/(2G) - 1 in [0, 0.5)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" min="160000000000" max="235000000000" start="210000000000"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="material.shear_modulus" valueReference="31" description="Shear modulus G (seed Table 1); scales the creep forces. Cross-constraint Poisson&apos;s ratio: nu = E/(2G) - 1 must lie in [0, 0.5), i.e. E/3 &lt; G &lt;= E/2." causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" min="71000000000" max="105000000000" start="79300000000"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="gravity" valueReference="32" description="Gravitational acceleration g." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" min="5" max="20" start="9.80665"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="suspension.stiffness" valueReference="40" description="Primary suspension stiffness k_cz per wheel (seed: k_cz)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" min="0" max="10000000000" start="1173000"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="suspension.damping" valueReference="41" description="Primary suspension damping c_cz per wheel (seed: c_cz)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" min="0" max="1000000" start="19600"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="rail.mass" valueReference="50" description="Effective mass of each rail M_r (seed: M_rL, M_rR)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="1" max="10000" start="70"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="pad.stiffness" valueReference="51" description="Rail pad stiffness k_rz (seed: k_rz)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" min="100000" max="100000000000" start="65000000"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="pad.damping" valueReference="52" description="Rail pad damping c_rz (seed: c_rz)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" min="0" max="1000000" start="75000"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="sleeper.mass" valueReference="53" description="Mass of the whole sleeper (seed: M_s in each per-end equation; docs/model.md, section 7)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="1" max="10000" start="251"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="sleeper.roll_inertia" valueReference="54" description="Sleeper roll inertia I_sx (seed: I_sx); m L^2/12 for 2.6 m." causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" min="10" max="10000" start="141"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="ballast.stiffness" valueReference="55" description="Ballast stiffness k_sz under each sleeper end (seed: k_sz)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" min="100000" max="100000000000" start="137750000"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="ballast.damping" valueReference="56" description="Ballast damping c_sz under each sleeper end (seed: c_sz)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" min="0" max="1000000" start="58800"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="track.curve_radius" valueReference="60" description="Curve radius R_0 (seed Table 1)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="50" max="10000000" start="300"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="track.curve_direction" valueReference="61" description="1: left-hand curve (left wheel inner, the seed&apos;s case); -1: right-hand; 0: straight track (cant must be 0)." causality="parameter" variability="fixed" initial="exact">
      <Integer min="-1" max="1" start="1"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="track.cant" valueReference="62" description="Cant (superelevation of the outer rail). Cant vs gauge constraint: |cant| &lt; geometry.a0 (cant angle below 30 degrees); 0 on straight track (track.curve_direction = 0)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="-0.3" max="0.3" start="0.12"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="contact.tangential_law" valueReference="70" description="1: Kalker&apos;s linear theory (seed eq. 3-4, 16-17); 2: Kalker&apos;s simplified theory (seed eq. 8-9)." causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="2" start="1"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="contact.kalker_source" valueReference="71" description="1: Kalker coefficients from the seed&apos;s fits (eq. 5-7); 2: from Kalker&apos;s table (1990, E.3) interpolated in a/b and nu." causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="2" start="1"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="contact.saturation" valueReference="72" description="Saturate creep forces at mu N (Shen-Hedrick-Elkins), so that the tangential force never exceeds the friction limit; false = the seed&apos;s unsaturated linear theory." causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="contact.friction_coefficient" valueReference="73" description="Friction coefficient mu for the saturation." causality="parameter" variability="fixed" initial="exact">
      <Real min="0.01" max="2" start="0.3"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="contact.irregularity_input" valueReference="74" description="What the Hertz spring is fed with, delta = z_r - z_wheel - input: 0 = the raw radial deviation (the seed); 1 = the wheel-centre trajectory of the rigid wheel (rolling envelope); 2 = that trajectory averaged over the contact patch at the nominal static load (contact filter 2 J1(ka)/(ka)). Contact patch constraint: with 2, the contact half-length a = a1 N^(1/3) at the nominal load must stay below a quarter of the circumference." causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="2" start="1"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="contact.roll_rate_creepage" valueReference="75" description="Keep the seed&apos;s roll-rate term -+(d_c/2) dphi_w/dt / v in the longitudinal creepage (seed eq. 15); false = without it: rolling about the track axis moves the contact point sideways and vertically, not forward." causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="solver.method" valueReference="80" description="1: fixed-step RK4 (the seed&apos;s method); 2: adaptive Dormand-Prince 5(4)." causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="2" start="1"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="solver.rk4_step" valueReference="81" description="RK4 internal step: each communication step is split into equal steps of at most this. 0 (the default) = automatic: 1.25e-4 s, or less where the model linearised at the static equilibrium of the parameters needs it (the step times the Jacobian&apos;s spectral radius at most 0.6, as at the default parameters; at most half the RK4 stability limit); chosen at initialization and again after a change of vehicle.speed, logged under logSolver. With solver.locate_events, 1.25e-4 s keeps the peak normal force of the default passage and of a 0.3 mm flat at 80 km/h within 0.1 % of a converged reference at ~600x real time (docs/performance.md, section &quot;Steps that end on the kinks&quot;); the seed&apos;s parameter set uses 1e-5 s. RK4 stability constraint: the step must satisfy RK4&apos;s stability limit for the model linearised at the initial state (it shrinks at low speed, with a stiff track or light masses); a step beyond it is refused at initialization with the largest stable step in the message." causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" max="0.0005" start="0"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="solver.relative_tolerance" valueReference="82" description="DOPRI5 relative tolerance." causality="parameter" variability="fixed" initial="exact">
      <Real min="1e-13" max="0.1" start="1e-6"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="solver.absolute_tolerance" valueReference="83" description="DOPRI5 absolute tolerance (m, rad, m/s, rad/s)." causality="parameter" variability="fixed" initial="exact">
      <Real min="1e-16" max="0.01" start="1e-10"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="solver.max_step" valueReference="84" description="DOPRI5 largest internal step." causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="1e-8" max="1" start="0.001"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="solver.max_steps" valueReference="85" description="Cap on internal integrator steps per fmi2DoStep (RK4: refused before any work if more equal steps are needed, or more trajectory corners lie inside; each corner adds one step, each located contact change at most nine, at most 64 changes per step; DOPRI5: attempts, the step stops at the last accepted point). Beyond it fmi2DoStep returns fmi2Discard, so that a tiny adaptive step or a huge communication step cannot hang the host. Default 10^6: a 10 s step at RK4 steps of 1e-5 s (125 s at the automatic step&apos;s 1.25e-4 s), ~1 s of CPU." causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="2147483647" start="1000000"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="solver.track_step" valueReference="86" description="Fixed internal step over the discretely supported track (track.model = 1): the track is stepped exactly, the wheelset by the trapezoidal rule with the contact solved implicitly at the step&apos;s end (docs/track.md, section 8); each communication step is split into equal steps of at most this length. Not used with track.model = 0." causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="1e-7" max="0.001" start="5e-5"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="solver.locate_events" valueReference="87" description="End the integrator&apos;s internal steps where the right-hand side has a kink (track.model = 0): RK4 at each contact loss and recovery (the penetration&apos;s sign change, located within the step by regula falsi, at most 64 per communication step) and, with DOPRI5 too, at each corner of the wheel-centre trajectory (contact.irregularity_input = 1; known in advance, and announced as time events in Model Exchange). Keeps RK4&apos;s fourth order through impacts with contact loss (docs/performance.md, section &quot;Steps that end on the kinks&quot;); false = equal steps straight through them (the seed&apos;s)." causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="coupling.mode" valueReference="90" description="0: standalone (the seed&apos;s fixed coach; static loads F_A, F_B act through the suspension); 1: coupled to a vehicle model: the suspension&apos;s upper ends follow bogie.*.z/v from the unloaded reference, no internal static preload, suspension.*.F is what the partner applies to its bogie frame (docs/coupling.md)." causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="1" start="0"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="wheel.left.radius" valueReference="100" description="Nominal rolling radius r of the wheel (seed: r). Sets Hertz curvature, circumference and creepages." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.1" max="2" start="0.43"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="wheel.left.transverse_radius" valueReference="101" description="Transverse radius of the wheel tread; 0 = infinite (conical tread)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="1000000" start="0"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="wheel.left.rail_crown_radius" valueReference="102" description="Transverse (crown) radius of the rail head under this wheel." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.01" max="1000000" start="0.3"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="wheel.left.contact_angle" valueReference="103" description="Contact angle; gives the spin creepage sin(angle)/r. A large angle&apos;s spin creep moment can lift a wheel off (lift-off constraint, docs/parameters.md section 4)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" min="-1.2" max="1.2" start="0"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="wheel.left.hertz.K_H" valueReference="104" description="Override of the Hertz constant K_H (seed eq. 1); 0 = computed from the radii, E and nu. Used only when hertz.a1 and hertz.b1 are set too (all three &gt; 0)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m1.5" min="0" max="10000000000000" start="0"/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="wheel.left.hertz.a1" valueReference="105" description="Override of the longitudinal semi-axis at 1 N (seed: a_L/a_R), a = a1 N^(1/3); 0 = computed. Used only with hertz.K_H and hertz.b1." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/N(1/3)" min="0" max="0.01" start="0"/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="wheel.left.hertz.b1" valueReference="106" description="Override of the lateral semi-axis at 1 N (seed: b_L/b_R), b = b1 N^(1/3); 0 = computed. Used only with hertz.K_H and hertz.a1." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/N(1/3)" min="0" max="0.01" start="0"/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="wheel.left.flat.depth" valueReference="110" description="Depth of the wheel flat (shape: flat.shape). Rounded: 0 = none. Chord: 0 = from flat.length by (l/2)^2 = 2 r d - d^2 (both 0: none)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="0.01" start="0"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="wheel.left.flat.length" valueReference="111" description="Length of the flat. Rounded: 0 = sqrt(16 r d) (flat worn round). Chord: the chord, 0 = from flat.depth; with both given they must satisfy (l/2)^2 = 2 r d - d^2 to 1e-6. Flat length constraint: shorter than half the circumference, pi x wheel radius. Chord flat constraint: a chord is shorter than the diameter, 2 x wheel radius, at most 0.01 m deep, and with flat.depth given too must satisfy the chord relation." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="1" start="0"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="wheel.left.flat.position" valueReference="112" description="Angle of the flat&apos;s centre from the contact point at the start." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" min="-100" max="100" start="0"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="wheel.left.polygon.order" valueReference="113" description="Order (lobes) of a polygonal out-of-roundness; 0 = none." causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="100" start="0"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="wheel.left.polygon.amplitude" valueReference="114" description="Radial amplitude of the polygon: eps = A cos(n theta - phase)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="-0.01" max="0.01" start="0"/>
    </ScalarVariable>
    <!-- index 57 -->
    <ScalarVariable name="wheel.left.polygon.phase" valueReference="115" description="Phase of the polygon." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" min="-100" max="100" start="0"/>
    </ScalarVariable>
    <!-- index 58 -->
    <ScalarVariable name="wheel.left.profile_file" valueReference="116" description="Measured/synthetic profile CSV (angle_rad|angle_deg|arc_length_m, deviation_m), relative to the FMU&apos;s resources/ or absolute; &quot;&quot; = none." causality="parameter" variability="fixed" initial="exact">
      <String start="profiles/synthetic_left.csv"/>
    </ScalarVariable>
    <!-- index 59 -->
    <ScalarVariable name="wheel.left.flat.shape" valueReference="117" description="0: rounded (haversine) flat, eps = (d/2)(1 - cos(2 pi x / L)); 1: new, sharp-edged flat, a chord of the wheel circle." causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="1" start="0"/>
    </ScalarVariable>
    <!-- index 60 -->
    <ScalarVariable name="wheel.right.radius" valueReference="200" description="Nominal rolling radius r of the wheel (seed: r). Sets Hertz curvature, circumference and creepages." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.1" max="2" start="0.43"/>
    </ScalarVariable>
    <!-- index 61 -->
    <ScalarVariable name="wheel.right.transverse_radius" valueReference="201" description="Transverse radius of the wheel tread; 0 = infinite (conical tread)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="1000000" start="0"/>
    </ScalarVariable>
    <!-- index 62 -->
    <ScalarVariable name="wheel.right.rail_crown_radius" valueReference="202" description="Transverse (crown) radius of the rail head under this wheel." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.01" max="1000000" start="0.3"/>
    </ScalarVariable>
    <!-- index 63 -->
    <ScalarVariable name="wheel.right.contact_angle" valueReference="203" description="Contact angle; gives the spin creepage sin(angle)/r. A large angle&apos;s spin creep moment can lift a wheel off (lift-off constraint, docs/parameters.md section 4)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" min="-1.2" max="1.2" start="0"/>
    </ScalarVariable>
    <!-- index 64 -->
    <ScalarVariable name="wheel.right.hertz.K_H" valueReference="204" description="Override of the Hertz constant K_H (seed eq. 1); 0 = computed from the radii, E and nu. Used only when hertz.a1 and hertz.b1 are set too (all three &gt; 0)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m1.5" min="0" max="10000000000000" start="0"/>
    </ScalarVariable>
    <!-- index 65 -->
    <ScalarVariable name="wheel.right.hertz.a1" valueReference="205" description="Override of the longitudinal semi-axis at 1 N (seed: a_L/a_R), a = a1 N^(1/3); 0 = computed. Used only with hertz.K_H and hertz.b1." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/N(1/3)" min="0" max="0.01" start="0"/>
    </ScalarVariable>
    <!-- index 66 -->
    <ScalarVariable name="wheel.right.hertz.b1" valueReference="206" description="Override of the lateral semi-axis at 1 N (seed: b_L/b_R), b = b1 N^(1/3); 0 = computed. Used only with hertz.K_H and hertz.a1." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/N(1/3)" min="0" max="0.01" start="0"/>
    </ScalarVariable>
    <!-- index 67 -->
    <ScalarVariable name="wheel.right.flat.depth" valueReference="210" description="Depth of the wheel flat (shape: flat.shape). Rounded: 0 = none. Chord: 0 = from flat.length by (l/2)^2 = 2 r d - d^2 (both 0: none)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="0.01" start="0"/>
    </ScalarVariable>
    <!-- index 68 -->
    <ScalarVariable name="wheel.right.flat.length" valueReference="211" description="Length of the flat. Rounded: 0 = sqrt(16 r d) (flat worn round). Chord: the chord, 0 = from flat.depth; with both given they must satisfy (l/2)^2 = 2 r d - d^2 to 1e-6. Flat length constraint: shorter than half the circumference, pi x wheel radius. Chord flat constraint: a chord is shorter than the diameter, 2 x wheel radius, at most 0.01 m deep, and with flat.depth given too must satisfy the chord relation." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="1" start="0"/>
    </ScalarVariable>
    <!-- index 69 -->
    <ScalarVariable name="wheel.right.flat.position" valueReference="212" description="Angle of the flat&apos;s centre from the contact point at the start." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" min="-100" max="100" start="0"/>
    </ScalarVariable>
    <!-- index 70 -->
    <ScalarVariable name="wheel.right.polygon.order" valueReference="213" description="Order (lobes) of a polygonal out-of-roundness; 0 = none." causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="100" start="0"/>
    </ScalarVariable>
    <!-- index 71 -->
    <ScalarVariable name="wheel.right.polygon.amplitude" valueReference="214" description="Radial amplitude of the polygon: eps = A cos(n theta - phase)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="-0.01" max="0.01" start="0"/>
    </ScalarVariable>
    <!-- index 72 -->
    <ScalarVariable name="wheel.right.polygon.phase" valueReference="215" description="Phase of the polygon." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" min="-100" max="100" start="0"/>
    </ScalarVariable>
    <!-- index 73 -->
    <ScalarVariable name="wheel.right.profile_file" valueReference="216" description="Measured/synthetic profile CSV (angle_rad|angle_deg|arc_length_m, deviation_m), relative to the FMU&apos;s resources/ or absolute; &quot;&quot; = none." causality="parameter" variability="fixed" initial="exact">
      <String start="profiles/synthetic_right.csv"/>
    </ScalarVariable>
    <!-- index 74 -->
    <ScalarVariable name="wheel.right.flat.shape" valueReference="217" description="0: rounded (haversine) flat, eps = (d/2)(1 - cos(2 pi x / L)); 1: new, sharp-edged flat, a chord of the wheel circle." causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="1" start="0"/>
    </ScalarVariable>
    <!-- index 75 -->
    <ScalarVariable name="track.model" valueReference="300" description="0: the lumped track (one rail mass per side on one pad, one sleeper on the ballast; the seed&apos;s); 1: each rail a Timoshenko beam on discrete supports (pad, sleeper, ballast per sleeper), a ring of track.sleepers spans (docs/track.md). With 1, rail.*.z/v are the rail under each wheel, sleeper.* the sleeper nearest the wheels; the pads, sleepers and ballast per support are pad.*, sleeper.*, ballast.*, geometry.d_r, geometry.d_b. Model Exchange constraint: 1 is refused in Model Exchange (FMI 2.0 fixes the number of states: Model Exchange keeps the lumped track&apos;s 12). Track solver constraint: 1 needs solver.method = 1 (the track is stepped with solver.track_step, not by DOPRI5)." causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="1" start="0"/>
    </ScalarVariable>
    <!-- index 76 -->
    <ScalarVariable name="track.sleepers" valueReference="301" description="Number of sleepers of the modelled ring track (track.model = 1): periodic, so the wheels never reach an end; 32 make transients and receptances independent of the length. Bounds the set-up&apos;s work and memory (each sleeper adds a wave&apos;s eigenproblem and its modes). Track size constraint: with track.elements_per_span and track.mode_cutoff_frequency it must keep each mode shape table within 2^21 entries (refused at initialization, not allocated)." causality="parameter" variability="fixed" initial="exact">
      <Integer min="4" max="256" start="32"/>
    </ScalarVariable>
    <!-- index 77 -->
    <ScalarVariable name="track.sleeper_spacing" valueReference="302" description="Distance between sleepers (track.model = 1)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.05" max="5" start="0.6"/>
    </ScalarVariable>
    <!-- index 78 -->
    <ScalarVariable name="track.rail.young_modulus" valueReference="303" description="Young&apos;s modulus E of the rail steel (track.model = 1)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" min="1000000000" max="1000000000000" start="210000000000"/>
    </ScalarVariable>
    <!-- index 79 -->
    <ScalarVariable name="track.rail.shear_modulus" valueReference="304" description="Shear modulus G of the rail steel (track.model = 1)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" min="1000000000" max="1000000000000" start="79300000000"/>
    </ScalarVariable>
    <!-- index 80 -->
    <ScalarVariable name="track.rail.density" valueReference="305" description="Density of the rail steel (track.model = 1); with track.rail.area the rail weighs 60.37 kg/m." causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg/m3" min="1000" max="20000" start="7850"/>
    </ScalarVariable>
    <!-- index 81 -->
    <ScalarVariable name="track.rail.area" valueReference="306" description="Cross-section area A of the rail (track.model = 1)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m2" min="0.0001" max="0.1" start="0.00769"/>
    </ScalarVariable>
    <!-- index 82 -->
    <ScalarVariable name="track.rail.second_moment" valueReference="307" description="Second moment of area I of the rail about its horizontal axis (track.model = 1)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m4" min="1e-7" max="0.001" start="3.055e-5"/>
    </ScalarVariable>
    <!-- index 83 -->
    <ScalarVariable name="track.rail.shear_coefficient" valueReference="308" description="Timoshenko shear coefficient kappa of the rail section (track.model = 1)." causality="parameter" variability="fixed" initial="exact">
      <Real min="0.01" max="1" start="0.4"/>
    </ScalarVariable>
    <!-- index 84 -->
    <ScalarVariable name="track.wheel_start" valueReference="309" description="Position of the wheels at the start relative to the sleepers, from sleeper 0 in the direction of travel (track.model = 1): 0 = over a sleeper, half the spacing = mid-span. Wheel start constraint: must lie in [0, track.sleeper_spacing)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="5" start="0"/>
    </ScalarVariable>
    <!-- index 85 -->
    <ScalarVariable name="track.observation_position" valueReference="310" description="Fixed point of the track where rail.*.z_observation is taken, from sleeper 0 (track.model = 1). Observation position constraint: must lie on the ring, in [0, track.sleepers x track.sleeper_spacing)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="1280" start="9.9"/>
    </ScalarVariable>
    <!-- index 86 -->
    <ScalarVariable name="track.elements_per_span" valueReference="311" description="Timoshenko finite elements per span of each rail (track.model = 1)." causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="32" start="12"/>
    </ScalarVariable>
    <!-- index 87 -->
    <ScalarVariable name="track.mode_cutoff_frequency" valueReference="312" description="Highest natural frequency of the track modes kept (track.model = 1); the modes above keep their static flexibility (track.static_correction)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="Hz" min="1" max="50000" start="5000"/>
    </ScalarVariable>
    <!-- index 88 -->
    <ScalarVariable name="track.static_correction" valueReference="313" description="Add the static flexibility of the modes above the cutoff (the mode-acceleration method), so that static deflections are exact whatever the cutoff (track.model = 1)." causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- index 89 -->
    <ScalarVariable name="bogie.left.z" valueReference="500" description="Vertical displacement of the upper end of the left primary suspension (bogie frame), from the reference; 0 = the seed&apos;s fixed coach. Bounded to +-1 m, 20 x the suspension&apos;s static deflection: the linear spring has no travel limit and its force beyond that is more than the wheelset model can carry (docs/parameters.md, section 5)." causality="input" variability="continuous">
      <Real unit="m" min="-1" max="1" start="0"/>
    </ScalarVariable>
    <!-- index 90 -->
    <ScalarVariable name="bogie.right.z" valueReference="501" description="Vertical displacement of the upper end of the right primary suspension. Bounded to +-1 m (see bogie.left.z)." causality="input" variability="continuous">
      <Real unit="m" min="-1" max="1" start="0"/>
    </ScalarVariable>
    <!-- index 91 -->
    <ScalarVariable name="bogie.left.v" valueReference="502" description="Vertical velocity of the upper end of the left primary suspension. Bounded to +-10 m/s, 100 x the velocities of running on irregular track (docs/parameters.md, section 5)." causality="input" variability="continuous">
      <Real unit="m/s" min="-10" max="10" start="0"/>
    </ScalarVariable>
    <!-- index 92 -->
    <ScalarVariable name="bogie.right.v" valueReference="503" description="Vertical velocity of the upper end of the right primary suspension. Bounded to +-10 m/s (see bogie.left.v)." causality="input" variability="continuous">
      <Real unit="m/s" min="-10" max="10" start="0"/>
    </ScalarVariable>
    <!-- index 93 -->
    <ScalarVariable name="suspension.left.F_ext" valueReference="504" description="Extra vertical force on the wheelset at the left suspension, upward positive. Bounded to +-1 MN, ~17 x the static wheel load, beyond the linear track and Hertz models&apos; range (docs/parameters.md, section 5)." causality="input" variability="continuous">
      <Real unit="N" min="-1000000" max="1000000" start="0"/>
    </ScalarVariable>
    <!-- index 94 -->
    <ScalarVariable name="suspension.right.F_ext" valueReference="505" description="Extra vertical force on the wheelset at the right suspension, upward positive. Bounded to +-1 MN (see suspension.left.F_ext)." causality="input" variability="continuous">
      <Real unit="N" min="-1000000" max="1000000" start="0"/>
    </ScalarVariable>
    <!-- index 95 -->
    <ScalarVariable name="vehicle.static_load_applied.left" valueReference="900" description="Static load F_A on the left suspension in use (computed from the coach or given)." causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 96 -->
    <ScalarVariable name="vehicle.static_load_applied.right" valueReference="901" description="Static load F_B on the right suspension in use." causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 97 -->
    <ScalarVariable name="track.cant_angle" valueReference="902" description="Cant angle asin(cant / 2 a0)." causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 98 -->
    <ScalarVariable name="material.poisson_ratio" valueReference="903" description="Poisson&apos;s ratio E/2G - 1." causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 99 -->
    <ScalarVariable name="contact.left.K_H" valueReference="904" description="Hertz constant K_H in use, left (seed eq. 1)." causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="N/m1.5"/>
    </ScalarVariable>
    <!-- index 100 -->
    <ScalarVariable name="contact.right.K_H" valueReference="905" description="Hertz constant K_H in use, right." causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="N/m1.5"/>
    </ScalarVariable>
    <!-- index 101 -->
    <ScalarVariable name="contact.left.a1" valueReference="906" description="Longitudinal semi-axis at 1 N in use, left." causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="m/N(1/3)"/>
    </ScalarVariable>
    <!-- index 102 -->
    <ScalarVariable name="contact.right.a1" valueReference="907" description="Longitudinal semi-axis at 1 N in use, right." causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="m/N(1/3)"/>
    </ScalarVariable>
    <!-- index 103 -->
    <ScalarVariable name="contact.left.b1" valueReference="908" description="Lateral semi-axis at 1 N in use, left." causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="m/N(1/3)"/>
    </ScalarVariable>
    <!-- index 104 -->
    <ScalarVariable name="contact.right.b1" valueReference="909" description="Lateral semi-axis at 1 N in use, right." causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="m/N(1/3)"/>
    </ScalarVariable>
    <!-- index 105 -->
    <ScalarVariable name="track.balance_speed" valueReference="910" description="Speed at which the cant balances the curve: sqrt(g R0 tan(theta))." causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 106 -->
    <ScalarVariable name="contact.left.N" valueReference="1000" description="Normal contact force (seed eq. 1, fig. 8)." causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 107 -->
    <ScalarVariable name="contact.right.N" valueReference="1001" description="Normal contact force (seed eq. 1, fig. 8)." causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 108 -->
    <ScalarVariable name="contact.left.Fx" valueReference="1002" description="Longitudinal creep force on the wheel (seed eq. 16-17, fig. 10)." causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 109 -->
    <ScalarVariable name="contact.right.Fx" valueReference="1003" description="Longitudinal creep force on the wheel (seed eq. 16-17, fig. 10)." causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 110 -->
    <ScalarVariable name="contact.left.Fy" valueReference="1004" description="Lateral creep force on the wheel (seed eq. 16-17, fig. 9)." causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 111 -->
    <ScalarVariable name="contact.right.Fy" valueReference="1005" description="Lateral creep force on the wheel (seed eq. 16-17, fig. 9)." causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 112 -->
    <ScalarVariable name="wheel.left.z" valueReference="1010" description="Vertical displacement of the wheel at the contact point (seed: z_wL/z_wR, fig. 5)." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 113 -->
    <ScalarVariable name="wheel.right.z" valueReference="1011" description="Vertical displacement of the wheel at the contact point (seed: z_wL/z_wR, fig. 5)." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 114 -->
    <ScalarVariable name="wheel.left.v" valueReference="1012" description="Vertical velocity of the wheel at the contact point." causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 115 -->
    <ScalarVariable name="wheel.right.v" valueReference="1013" description="Vertical velocity of the wheel at the contact point." causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 116 -->
    <ScalarVariable name="wheelset.z" valueReference="1020" description="Wheelset bounce z_w (centre)." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 117 -->
    <ScalarVariable name="wheelset.phi" valueReference="1021" description="Wheelset roll phi_w, left side up positive (seed: phi_w, fig. 5c)." causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 118 -->
    <ScalarVariable name="wheelset.v" valueReference="1022" description="Wheelset bounce velocity." causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 119 -->
    <ScalarVariable name="wheelset.omega" valueReference="1023" description="Wheelset roll rate." causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 120 -->
    <ScalarVariable name="rail.left.z" valueReference="1030" description="Rail vertical displacement (seed: z_rL/z_rR, fig. 6); with track.model = 1 the rail under the wheel." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 121 -->
    <ScalarVariable name="rail.right.z" valueReference="1031" description="Rail vertical displacement (seed: z_rL/z_rR, fig. 6); with track.model = 1 the rail under the wheel." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 122 -->
    <ScalarVariable name="rail.left.v" valueReference="1032" description="Rail vertical velocity." causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 123 -->
    <ScalarVariable name="rail.right.v" valueReference="1033" description="Rail vertical velocity." causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 124 -->
    <ScalarVariable name="sleeper.left.z" valueReference="1040" description="Sleeper displacement under the rail seat (seed: z_sL/z_sR, fig. 7); with track.model = 1 of the sleeper nearest the wheels." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 125 -->
    <ScalarVariable name="sleeper.right.z" valueReference="1041" description="Sleeper displacement under the rail seat (seed: z_sL/z_sR, fig. 7); with track.model = 1 of the sleeper nearest the wheels." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 126 -->
    <ScalarVariable name="sleeper.z" valueReference="1042" description="Sleeper bounce z_s (centre); with track.model = 1 of the sleeper nearest the wheels." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 127 -->
    <ScalarVariable name="sleeper.phi" valueReference="1043" description="Sleeper roll phi_s (seed: phi_s, fig. 7c); with track.model = 1 of the sleeper nearest the wheels." causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 128 -->
    <ScalarVariable name="sleeper.left.support_force" valueReference="1046" description="Force of the left rail on the sleeper through its pad, positive in compression (downward on the sleeper): with track.model = 1 that of the sleeper nearest the wheels (docs/track.md, section 6), with 0 of the one sleeper." causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 129 -->
    <ScalarVariable name="sleeper.right.support_force" valueReference="1047" description="Force of the right rail on the sleeper through its pad, positive in compression (see sleeper.left.support_force)." causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 130 -->
    <ScalarVariable name="suspension.left.F" valueReference="1050" description="Force the primary suspension exerts on the bogie frame, upward positive (static load + spring + damper)." causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 131 -->
    <ScalarVariable name="suspension.right.F" valueReference="1051" description="Force the primary suspension exerts on the bogie frame, upward positive (static load + spring + damper)." causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 132 -->
    <ScalarVariable name="contact.left.penetration" valueReference="1060" description="Penetration delta = z_r - z_wheel - eps (negative: wheel lifted)." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 133 -->
    <ScalarVariable name="contact.right.penetration" valueReference="1061" description="Penetration delta = z_r - z_wheel - eps (negative: wheel lifted)." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 134 -->
    <ScalarVariable name="contact.left.a" valueReference="1062" description="Contact ellipse semi-axis in the rolling direction, a = a1 N^(1/3)." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 135 -->
    <ScalarVariable name="contact.right.a" valueReference="1063" description="Contact ellipse semi-axis in the rolling direction, a = a1 N^(1/3)." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 136 -->
    <ScalarVariable name="contact.left.b" valueReference="1064" description="Contact ellipse lateral semi-axis, b = b1 N^(1/3)." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 137 -->
    <ScalarVariable name="contact.right.b" valueReference="1065" description="Contact ellipse lateral semi-axis, b = b1 N^(1/3)." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 138 -->
    <ScalarVariable name="contact.left.creepage.longitudinal" valueReference="1070" description="Longitudinal creepage (seed eq. 15, corrected)." causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 139 -->
    <ScalarVariable name="contact.right.creepage.longitudinal" valueReference="1071" description="Longitudinal creepage (seed eq. 15, corrected)." causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 140 -->
    <ScalarVariable name="contact.left.creepage.lateral" valueReference="1072" description="Lateral creepage r dphi_w/dt / v (seed eq. 15, corrected)." causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 141 -->
    <ScalarVariable name="contact.right.creepage.lateral" valueReference="1073" description="Lateral creepage r dphi_w/dt / v (seed eq. 15, corrected)." causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 142 -->
    <ScalarVariable name="contact.left.creepage.spin" valueReference="1074" description="Spin creepage sin(contact angle)/r." causality="output" variability="continuous" initial="calculated">
      <Real unit="1/m"/>
    </ScalarVariable>
    <!-- index 143 -->
    <ScalarVariable name="contact.right.creepage.spin" valueReference="1075" description="Spin creepage sin(contact angle)/r." causality="output" variability="continuous" initial="calculated">
      <Real unit="1/m"/>
    </ScalarVariable>
    <!-- index 144 -->
    <ScalarVariable name="contact.left.in_contact" valueReference="1080" description="Whether the wheel touches the rail (N &gt; 0)." causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <!-- index 145 -->
    <ScalarVariable name="contact.right.in_contact" valueReference="1081" description="Whether the wheel touches the rail (N &gt; 0)." causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <!-- index 146 -->
    <ScalarVariable name="contact.left.saturated" valueReference="1082" description="Whether the creep force is limited by friction." causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <!-- index 147 -->
    <ScalarVariable name="contact.right.saturated" valueReference="1083" description="Whether the creep force is limited by friction." causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <!-- index 148 -->
    <ScalarVariable name="wheel.left.irregularity" valueReference="1090" description="Radial depth of the tread irregularity under the wheel centre, eps (the raw deviation; positive: material missing)." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 149 -->
    <ScalarVariable name="wheel.right.irregularity" valueReference="1091" description="Radial depth of the tread irregularity under the wheel centre, eps (the raw deviation; positive: material missing)." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 150 -->
    <ScalarVariable name="wheel.left.trajectory" valueReference="1092" description="Vertical input the contact sees, delta = z_r - z_wheel - input (contact.irregularity_input): the wheel-centre trajectory (its drop below the round wheel&apos;s path), filtered or not; equal to wheel.*.irregularity with the raw input." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 151 -->
    <ScalarVariable name="wheel.right.trajectory" valueReference="1093" description="Vertical input the contact sees, delta = z_r - z_wheel - input (contact.irregularity_input): the wheel-centre trajectory (its drop below the round wheel&apos;s path), filtered or not; equal to wheel.*.irregularity with the raw input." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 152 -->
    <ScalarVariable name="track.distance" valueReference="1095" description="Distance rolled s (integral of the speed)." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 153 -->
    <ScalarVariable name="rail.left.z_observation" valueReference="1098" description="Left rail displacement at the fixed point track.observation_position (track.model = 1); with track.model = 0 the rail mass&apos;s, rail.left.z (the lumped rail has no extent along the track)." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 154 -->
    <ScalarVariable name="rail.right.z_observation" valueReference="1099" description="Right rail displacement at the fixed point track.observation_position (see rail.left.z_observation)." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 155 -->
    <ScalarVariable name="state.wheelset.z" valueReference="1200" description="Wheelset bounce z_w: the continuous state x[0] (Model Exchange, docs/model_exchange.md)." causality="local" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 156 -->
    <ScalarVariable name="state.wheelset.phi" valueReference="1201" description="Wheelset roll phi_w: the continuous state x[1] (Model Exchange, docs/model_exchange.md)." causality="local" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 157 -->
    <ScalarVariable name="state.rail.left.z" valueReference="1202" description="Left rail displacement z_rL: the continuous state x[2] (Model Exchange, docs/model_exchange.md)." causality="local" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 158 -->
    <ScalarVariable name="state.rail.right.z" valueReference="1203" description="Right rail displacement z_rR: the continuous state x[3] (Model Exchange, docs/model_exchange.md)." causality="local" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 159 -->
    <ScalarVariable name="state.sleeper.z" valueReference="1204" description="Sleeper bounce z_s: the continuous state x[4] (Model Exchange, docs/model_exchange.md)." causality="local" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 160 -->
    <ScalarVariable name="state.sleeper.phi" valueReference="1205" description="Sleeper roll phi_s: the continuous state x[5] (Model Exchange, docs/model_exchange.md)." causality="local" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 161 -->
    <ScalarVariable name="state.wheelset.v" valueReference="1206" description="Wheelset bounce velocity: the continuous state x[6] (Model Exchange, docs/model_exchange.md)." causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 162 -->
    <ScalarVariable name="state.wheelset.omega" valueReference="1207" description="Wheelset roll rate: the continuous state x[7] (Model Exchange, docs/model_exchange.md)." causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 163 -->
    <ScalarVariable name="state.rail.left.v" valueReference="1208" description="Left rail velocity: the continuous state x[8] (Model Exchange, docs/model_exchange.md)." causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 164 -->
    <ScalarVariable name="state.rail.right.v" valueReference="1209" description="Right rail velocity: the continuous state x[9] (Model Exchange, docs/model_exchange.md)." causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 165 -->
    <ScalarVariable name="state.sleeper.v" valueReference="1210" description="Sleeper bounce velocity: the continuous state x[10] (Model Exchange, docs/model_exchange.md)." causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 166 -->
    <ScalarVariable name="state.sleeper.omega" valueReference="1211" description="Sleeper roll rate: the continuous state x[11] (Model Exchange, docs/model_exchange.md)." causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 167 -->
    <ScalarVariable name="der(state.wheelset.z)" valueReference="1220" description="Time derivative of state.wheelset.z (docs/model.md, section 3)." causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="155"/>
    </ScalarVariable>
    <!-- index 168 -->
    <ScalarVariable name="der(state.wheelset.phi)" valueReference="1221" description="Time derivative of state.wheelset.phi (docs/model.md, section 3)." causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="156"/>
    </ScalarVariable>
    <!-- index 169 -->
    <ScalarVariable name="der(state.rail.left.z)" valueReference="1222" description="Time derivative of state.rail.left.z (docs/model.md, section 3)." causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="157"/>
    </ScalarVariable>
    <!-- index 170 -->
    <ScalarVariable name="der(state.rail.right.z)" valueReference="1223" description="Time derivative of state.rail.right.z (docs/model.md, section 3)." causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="158"/>
    </ScalarVariable>
    <!-- index 171 -->
    <ScalarVariable name="der(state.sleeper.z)" valueReference="1224" description="Time derivative of state.sleeper.z (docs/model.md, section 3)." causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="159"/>
    </ScalarVariable>
    <!-- index 172 -->
    <ScalarVariable name="der(state.sleeper.phi)" valueReference="1225" description="Time derivative of state.sleeper.phi (docs/model.md, section 3)." causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="160"/>
    </ScalarVariable>
    <!-- index 173 -->
    <ScalarVariable name="der(state.wheelset.v)" valueReference="1226" description="Time derivative of state.wheelset.v (docs/model.md, section 3)." causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" derivative="161"/>
    </ScalarVariable>
    <!-- index 174 -->
    <ScalarVariable name="der(state.wheelset.omega)" valueReference="1227" description="Time derivative of state.wheelset.omega (docs/model.md, section 3)." causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s2" derivative="162"/>
    </ScalarVariable>
    <!-- index 175 -->
    <ScalarVariable name="der(state.rail.left.v)" valueReference="1228" description="Time derivative of state.rail.left.v (docs/model.md, section 3)." causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" derivative="163"/>
    </ScalarVariable>
    <!-- index 176 -->
    <ScalarVariable name="der(state.rail.right.v)" valueReference="1229" description="Time derivative of state.rail.right.v (docs/model.md, section 3)." causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" derivative="164"/>
    </ScalarVariable>
    <!-- index 177 -->
    <ScalarVariable name="der(state.sleeper.v)" valueReference="1230" description="Time derivative of state.sleeper.v (docs/model.md, section 3)." causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" derivative="165"/>
    </ScalarVariable>
    <!-- index 178 -->
    <ScalarVariable name="der(state.sleeper.omega)" valueReference="1231" description="Time derivative of state.sleeper.omega (docs/model.md, section 3)." causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s2" derivative="166"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="106" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="107" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="108" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="109" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="110" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="111" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="112" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="113" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="114" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="115" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="116" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="117" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="118" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="119" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="120" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="121" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="122" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="123" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="124" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="125" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="126" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="127" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="128" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="129" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="130" dependencies="89 91 155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="131" dependencies="90 92 155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="132" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="133" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="134" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="135" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="136" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="137" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="138" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="139" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="140" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="141" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="142" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="143" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="144" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="145" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="146" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="147" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="148" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="149" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="150" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="151" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="152" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="153" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
      <Unknown index="154" dependencies="155 156 157 158 159 160 161 162 163 164 165 166"/>
    </Outputs>
    <Derivatives>
      <Unknown index="167" dependencies="161"/>
      <Unknown index="168" dependencies="162"/>
      <Unknown index="169" dependencies="163"/>
      <Unknown index="170" dependencies="164"/>
      <Unknown index="171" dependencies="165"/>
      <Unknown index="172" dependencies="166"/>
      <Unknown index="173" dependencies="89 90 91 92 93 94 155 156 157 158 161"/>
      <Unknown index="174" dependencies="89 90 91 92 93 94 155 156 157 158 162"/>
      <Unknown index="175" dependencies="155 156 157 159 160 163 165 166"/>
      <Unknown index="176" dependencies="155 156 158 159 160 164 165 166"/>
      <Unknown index="177" dependencies="157 158 159 163 164 165"/>
      <Unknown index="178" dependencies="157 158 160 163 164 166"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="95"/>
      <Unknown index="96"/>
      <Unknown index="97"/>
      <Unknown index="98"/>
      <Unknown index="99"/>
      <Unknown index="100"/>
      <Unknown index="101"/>
      <Unknown index="102"/>
      <Unknown index="103"/>
      <Unknown index="104"/>
      <Unknown index="105"/>
      <Unknown index="106"/>
      <Unknown index="107"/>
      <Unknown index="108"/>
      <Unknown index="109"/>
      <Unknown index="110"/>
      <Unknown index="111"/>
      <Unknown index="112"/>
      <Unknown index="113"/>
      <Unknown index="114"/>
      <Unknown index="115"/>
      <Unknown index="116"/>
      <Unknown index="117"/>
      <Unknown index="118"/>
      <Unknown index="119"/>
      <Unknown index="120"/>
      <Unknown index="121"/>
      <Unknown index="122"/>
      <Unknown index="123"/>
      <Unknown index="124"/>
      <Unknown index="125"/>
      <Unknown index="126"/>
      <Unknown index="127"/>
      <Unknown index="128"/>
      <Unknown index="129"/>
      <Unknown index="130"/>
      <Unknown index="131"/>
      <Unknown index="132"/>
      <Unknown index="133"/>
      <Unknown index="134"/>
      <Unknown index="135"/>
      <Unknown index="136"/>
      <Unknown index="137"/>
      <Unknown index="138"/>
      <Unknown index="139"/>
      <Unknown index="140"/>
      <Unknown index="141"/>
      <Unknown index="142"/>
      <Unknown index="143"/>
      <Unknown index="144"/>
      <Unknown index="145"/>
      <Unknown index="146"/>
      <Unknown index="147"/>
      <Unknown index="148"/>
      <Unknown index="149"/>
      <Unknown index="150"/>
      <Unknown index="151"/>
      <Unknown index="152"/>
      <Unknown index="153"/>
      <Unknown index="154"/>
      <Unknown index="155"/>
      <Unknown index="156"/>
      <Unknown index="157"/>
      <Unknown index="158"/>
      <Unknown index="159"/>
      <Unknown index="160"/>
      <Unknown index="161"/>
      <Unknown index="162"/>
      <Unknown index="163"/>
      <Unknown index="164"/>
      <Unknown index="165"/>
      <Unknown index="166"/>
      <Unknown index="167"/>
      <Unknown index="168"/>
      <Unknown index="169"/>
      <Unknown index="170"/>
      <Unknown index="171"/>
      <Unknown index="172"/>
      <Unknown index="173"/>
      <Unknown index="174"/>
      <Unknown index="175"/>
      <Unknown index="176"/>
      <Unknown index="177"/>
      <Unknown index="178"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
