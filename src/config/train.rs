//! The metro train (§2.1, Table 3, §3.1): six identical cars of one body, two bogies and four
//! wheelsets, with suspension, inertias, geometry, contact constant and speed.
//!
//! The raw serde schema (`Raw*`, unknown keys denied), converted into `model::site` and checked
//! by `Site::load`. Checks: positive masses,
//! stiffnesses and lengths, wheelbase inside the bogie spacing inside the car, and the static
//! check M·g/8 ≈ P0 (track-model §7.6), reported as a warning beyond 5 %.

use super::problem::Checker;
use crate::model::site::{InertiaLabelReading, Train};
use serde::Deserialize;

/// How Table 3's contradictory inertia labels were read (track-model §7.4).
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RawInertiaLabelReading {
    /// Trust the words "around x/y/z-axis" (x lateral, y along track, z up).
    AxisWords,
    /// Trust the symbol subscripts.
    Subscripts,
}

/// The train.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTrain {
    /// Number of cars (6 in the paper).
    pub n_cars: u32,
    /// Running speed, km/h (54 at the measurement).
    pub speed_km_h: f64,
    /// Car length l, m.
    pub car_length_m: f64,
    /// Half distance between bogie centres b, m.
    pub half_bogie_spacing_m: f64,
    /// Half wheelbase a, m.
    pub half_wheelbase_m: f64,
    /// Car-body mass M_c, kg.
    pub car_body_mass_kg: f64,
    /// Bogie-frame mass M_t, kg.
    pub bogie_mass_kg: f64,
    /// Wheelset mass M_w, kg.
    pub wheelset_mass_kg: f64,
    /// Static wheel–rail force per wheel P0, N.
    pub static_wheel_load_n: f64,
    /// Hertz contact constant G, m/N^(2/3).
    pub wheel_rail_contact_constant_m_n23: f64,
    /// Which reading of the inertia labels the values below follow.
    pub inertia_label_reading: RawInertiaLabelReading,
    /// Car-body pitch inertia, kg·m².
    pub car_body_pitch_inertia_kg_m2: f64,
    /// Car-body roll inertia, kg·m².
    pub car_body_roll_inertia_kg_m2: f64,
    /// Car-body yaw inertia, kg·m².
    pub car_body_yaw_inertia_kg_m2: f64,
    /// Bogie pitch inertia, kg·m².
    pub bogie_pitch_inertia_kg_m2: f64,
    /// Bogie roll inertia, kg·m².
    pub bogie_roll_inertia_kg_m2: f64,
    /// Bogie yaw inertia, kg·m².
    pub bogie_yaw_inertia_kg_m2: f64,
    /// Wheelset roll inertia, kg·m².
    pub wheelset_roll_inertia_kg_m2: f64,
    /// Secondary suspension stiffness k_t, N/m.
    pub secondary_stiffness_n_m: f64,
    /// Secondary suspension damping c_t, N·s/m.
    pub secondary_damping_n_s_m: f64,
    /// Primary suspension stiffness k_w, N/m.
    pub primary_stiffness_n_m: f64,
    /// Primary suspension damping c_w, N·s/m.
    pub primary_damping_n_s_m: f64,
}

pub(crate) fn check_train(t: &Train, ck: &mut Checker) {
    let p = "model.train";
    if t.n_cars == 0 {
        ck.err(&format!("{p}.n_cars"), "must be at least 1");
    }
    for (k, v) in [
        ("speed_km_h", t.speed_km_h),
        ("car_length_m", t.car_length_m),
        ("half_bogie_spacing_m", t.half_bogie_spacing_m),
        ("half_wheelbase_m", t.half_wheelbase_m),
        ("car_body_mass_kg", t.car_body_mass_kg),
        ("bogie_mass_kg", t.bogie_mass_kg),
        ("wheelset_mass_kg", t.wheelset_mass_kg),
        ("static_wheel_load_n", t.static_wheel_load_n),
        ("wheel_rail_contact_constant_m_n23", t.wheel_rail_contact_constant_m_n23),
        ("car_body_pitch_inertia_kg_m2", t.car_body_pitch_inertia_kg_m2),
        ("car_body_roll_inertia_kg_m2", t.car_body_roll_inertia_kg_m2),
        ("car_body_yaw_inertia_kg_m2", t.car_body_yaw_inertia_kg_m2),
        ("bogie_pitch_inertia_kg_m2", t.bogie_pitch_inertia_kg_m2),
        ("bogie_roll_inertia_kg_m2", t.bogie_roll_inertia_kg_m2),
        ("bogie_yaw_inertia_kg_m2", t.bogie_yaw_inertia_kg_m2),
        ("wheelset_roll_inertia_kg_m2", t.wheelset_roll_inertia_kg_m2),
        ("secondary_stiffness_n_m", t.secondary_stiffness_n_m),
        ("primary_stiffness_n_m", t.primary_stiffness_n_m),
    ] {
        ck.positive(&format!("{p}.{k}"), v);
    }
    ck.non_negative(&format!("{p}.secondary_damping_n_s_m"), t.secondary_damping_n_s_m);
    ck.non_negative(&format!("{p}.primary_damping_n_s_m"), t.primary_damping_n_s_m);
    if t.half_wheelbase_m >= t.half_bogie_spacing_m {
        ck.err(&format!("{p}.half_wheelbase_m"), "the wheelbase overlaps the other bogie");
    }
    if 2.0 * (t.half_bogie_spacing_m + t.half_wheelbase_m) >= t.car_length_m {
        ck.err(&format!("{p}.car_length_m"), "the outer wheelsets do not fit inside the car");
    }
    let implied = t.car_mass_kg() * G_N / 8.0;
    if implied.is_finite() && t.static_wheel_load_n > 0.0 {
        ck.consistent(
            &format!("{p}.static_wheel_load_n"),
            t.static_wheel_load_n,
            implied,
            0.05,
            "M·g/8",
        );
    }
}

impl From<RawInertiaLabelReading> for InertiaLabelReading {
    fn from(r: RawInertiaLabelReading) -> InertiaLabelReading {
        match r {
            RawInertiaLabelReading::AxisWords => InertiaLabelReading::AxisWords,
            RawInertiaLabelReading::Subscripts => InertiaLabelReading::Subscripts,
        }
    }
}

impl From<RawTrain> for Train {
    fn from(r: RawTrain) -> Train {
        Train {
            n_cars: r.n_cars,
            speed_km_h: r.speed_km_h,
            car_length_m: r.car_length_m,
            half_bogie_spacing_m: r.half_bogie_spacing_m,
            half_wheelbase_m: r.half_wheelbase_m,
            car_body_mass_kg: r.car_body_mass_kg,
            bogie_mass_kg: r.bogie_mass_kg,
            wheelset_mass_kg: r.wheelset_mass_kg,
            static_wheel_load_n: r.static_wheel_load_n,
            wheel_rail_contact_constant_m_n23: r.wheel_rail_contact_constant_m_n23,
            inertia_label_reading: r.inertia_label_reading.into(),
            car_body_pitch_inertia_kg_m2: r.car_body_pitch_inertia_kg_m2,
            car_body_roll_inertia_kg_m2: r.car_body_roll_inertia_kg_m2,
            car_body_yaw_inertia_kg_m2: r.car_body_yaw_inertia_kg_m2,
            bogie_pitch_inertia_kg_m2: r.bogie_pitch_inertia_kg_m2,
            bogie_roll_inertia_kg_m2: r.bogie_roll_inertia_kg_m2,
            bogie_yaw_inertia_kg_m2: r.bogie_yaw_inertia_kg_m2,
            wheelset_roll_inertia_kg_m2: r.wheelset_roll_inertia_kg_m2,
            secondary_stiffness_n_m: r.secondary_stiffness_n_m,
            secondary_damping_n_s_m: r.secondary_damping_n_s_m,
            primary_stiffness_n_m: r.primary_stiffness_n_m,
            primary_damping_n_s_m: r.primary_damping_n_s_m,
        }
    }
}

/// Standard gravity, m/s².
const G_N: f64 = 9.81;
