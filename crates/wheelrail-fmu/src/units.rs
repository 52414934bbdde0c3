//! The SI units WheelRail declares in `UnitDefinitions` (Vehicle.fmu derives its own from
//! its rows' unit names). Exponents of kg, m, s and rad.
//!
//! FMI 2.0 (section 2.2.2, `BaseUnit`) gives a unit's SI form as *integer* exponents of
//! the base units. The Hertz constant's N/m^1.5 (kg m^-1/2 s^-2) and the semi-axis
//! constants' m/N^(1/3) (kg^-1/3 m^2/3 s^2/3) have none: they are declared by name only,
//! without a `BaseUnit` (`base_unit: false`), so that no tool takes them for Pa or m.

use fmi2_export::slave::UnitDefinition;

const fn unit(name: &'static str, kg: i32, m: i32, s: i32, rad: i32) -> UnitDefinition {
    UnitDefinition {
        name,
        kg,
        m,
        s,
        rad,
        base_unit: true,
    }
}

/// A unit with no integer-exponent SI form: declared by name only.
const fn named_only(name: &'static str) -> UnitDefinition {
    UnitDefinition {
        name,
        kg: 0,
        m: 0,
        s: 0,
        rad: 0,
        base_unit: false,
    }
}

const M: UnitDefinition = unit("m", 0, 1, 0, 0);
const M_PER_S: UnitDefinition = unit("m/s", 0, 1, -1, 0);
const M_PER_S2: UnitDefinition = unit("m/s2", 0, 1, -2, 0);
const S: UnitDefinition = unit("s", 0, 0, 1, 0);
const KG: UnitDefinition = unit("kg", 1, 0, 0, 0);
const KG_M2: UnitDefinition = unit("kg.m2", 1, 2, 0, 0);
const N: UnitDefinition = unit("N", 1, 1, -2, 0);
const N_PER_M: UnitDefinition = unit("N/m", 1, 0, -2, 0);
const N_S_PER_M: UnitDefinition = unit("N.s/m", 1, 0, -1, 0);
const N_PER_M1_5: UnitDefinition = named_only("N/m1.5");
const PA: UnitDefinition = unit("Pa", 1, -1, -2, 0);
const RAD: UnitDefinition = unit("rad", 0, 0, 0, 1);
const RAD_PER_S: UnitDefinition = unit("rad/s", 0, 0, -1, 1);
const RAD_PER_S2: UnitDefinition = unit("rad/s2", 0, 0, -2, 1);
const PER_M: UnitDefinition = unit("1/m", 0, -1, 0, 0);
const M_PER_N1_3: UnitDefinition = named_only("m/N(1/3)");
const M2: UnitDefinition = unit("m2", 0, 2, 0, 0);
const M4: UnitDefinition = unit("m4", 0, 4, 0, 0);
const KG_PER_M3: UnitDefinition = unit("kg/m3", 1, -3, 0, 0);
const HZ: UnitDefinition = unit("Hz", 0, 0, -1, 0);

/// Every unit a variable of WheelRail uses, and only those (a test checks both ways).
pub static UNITS: &[UnitDefinition] = &[
    M, M_PER_S, M_PER_S2, S, KG, KG_M2, N, N_PER_M, N_S_PER_M, N_PER_M1_5, PA, RAD, RAD_PER_S,
    RAD_PER_S2, PER_M, M_PER_N1_3, M2, M4, KG_PER_M3, HZ,
];
