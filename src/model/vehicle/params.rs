//! The parameters of one car (paper §2.1, Table 3): masses, inertias, suspension, longitudinal
//! and lateral geometry, with the paper's values, the documented defaults for what the paper does
//! not give, and their validation.
//!
//! Readings taken here (track-model §5.1, §7.4, §7.5):
//! * Stiffness and damping are **per spring position**: one secondary spring per bogie side
//!   (4 per car) and one primary spring per axle box (8 per car), as printed in Table 3.
//! * The inertia labels of Table 3 contradict themselves; [`InertiaLabelReading`] selects the
//!   reading ([`CarParams::paper`]). The default follows the "around x/y/z-axis" words
//!   (bogie pitch 9.62e3, bogie roll 1206 kg·m²); the symbol subscripts give bogie pitch 2809 and
//!   roll 9620 kg·m². The wheelset roll inertia is 706 kg·m² in both readings.
//! * The lateral half-spacings of the contacts (b0), primary (b1) and secondary (b2) springs are
//!   not in the paper: b0 = 0.7465 m (standard gauge), b1 = b2 = 1.0 m (typical metro bogies,
//!   unverified). They only affect the roll (antisymmetric) part of the receptance.

use super::error::{non_negative, positive, VehicleError};
pub use crate::model::site::train::InertiaLabelReading;
use serde::{Deserialize, Serialize};

/// Default half lateral spacing of the two wheel–rail contact points b0, m (standard gauge,
/// track-model §7.5).
pub const DEFAULT_CONTACT_HALF_SPACING_M: f64 = 0.7465;
/// Default half lateral spacing of the primary springs (axle boxes) b1, m (not in the paper).
pub const DEFAULT_PRIMARY_HALF_SPACING_M: f64 = 1.0;
/// Default half lateral spacing of the secondary springs b2, m (not in the paper).
pub const DEFAULT_SECONDARY_HALF_SPACING_M: f64 = 1.0;

/// One car: a body on two bogies, each on two wheelsets. SI units throughout.
///
/// Longitudinal layout (y along the track, +y forward): bogie 0 at y = +b, bogie 1 at y = −b;
/// wheelsets 0..3 at y = b + a, b − a, −b + a, −b − a. Lateral layout: left side at +b_i,
/// right side at −b_i.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CarParams {
    /// Car length l (coupler to coupler), m. Only places the cars of a train.
    pub car_length_m: f64,
    /// Half distance between the bogie centres b, m.
    pub half_bogie_spacing_m: f64,
    /// Half wheelbase a, m.
    pub half_wheelbase_m: f64,
    /// Car-body mass M_c, kg.
    pub car_body_mass_kg: f64,
    /// Car-body pitch inertia (about the lateral axis through its centre of mass), kg·m².
    pub car_body_pitch_inertia_kg_m2: f64,
    /// Car-body roll inertia (about the longitudinal axis), kg·m².
    pub car_body_roll_inertia_kg_m2: f64,
    /// Bogie-frame mass M_t, kg.
    pub bogie_mass_kg: f64,
    /// Bogie pitch inertia, kg·m².
    pub bogie_pitch_inertia_kg_m2: f64,
    /// Bogie roll inertia, kg·m².
    pub bogie_roll_inertia_kg_m2: f64,
    /// Wheelset mass M_w, kg.
    pub wheelset_mass_kg: f64,
    /// Wheelset roll inertia (about the longitudinal axis), kg·m².
    pub wheelset_roll_inertia_kg_m2: f64,
    /// Secondary vertical stiffness k_t per spring (one per bogie side), N/m.
    pub secondary_stiffness_n_m: f64,
    /// Secondary vertical damping c_t per spring (one per bogie side), N·s/m.
    pub secondary_damping_n_s_m: f64,
    /// Primary vertical stiffness k_w per spring (one per axle box), N/m.
    pub primary_stiffness_n_m: f64,
    /// Primary vertical damping c_w per spring (one per axle box), N·s/m.
    pub primary_damping_n_s_m: f64,
    /// Half lateral spacing of the two wheel–rail contacts of a wheelset b0, m.
    pub contact_half_spacing_m: f64,
    /// Half lateral spacing of the primary springs b1, m.
    pub primary_half_spacing_m: f64,
    /// Half lateral spacing of the secondary springs b2, m.
    pub secondary_half_spacing_m: f64,
}

impl CarParams {
    /// The paper's car (Table 3) with the chosen reading of the inertia labels and the default
    /// lateral spacings.
    pub fn paper(reading: InertiaLabelReading) -> Self {
        let (bogie_pitch, bogie_roll) = match reading {
            InertiaLabelReading::AxisWords => (9.62e3, 1206.0),
            InertiaLabelReading::Subscripts => (2809.0, 9.62e3),
        };
        Self {
            car_length_m: 19.0,
            half_bogie_spacing_m: 6.3,
            half_wheelbase_m: 1.1,
            car_body_mass_kg: 4.3e4,
            car_body_pitch_inertia_kg_m2: 1.7e6,
            car_body_roll_inertia_kg_m2: 2.205e5,
            bogie_mass_kg: 3.6e3,
            bogie_pitch_inertia_kg_m2: bogie_pitch,
            bogie_roll_inertia_kg_m2: bogie_roll,
            wheelset_mass_kg: 1.7e3,
            wheelset_roll_inertia_kg_m2: 706.0,
            secondary_stiffness_n_m: 5.8e5,
            secondary_damping_n_s_m: 1.6e5,
            primary_stiffness_n_m: 1.4e6,
            primary_damping_n_s_m: 5.0e4,
            contact_half_spacing_m: DEFAULT_CONTACT_HALF_SPACING_M,
            primary_half_spacing_m: DEFAULT_PRIMARY_HALF_SPACING_M,
            secondary_half_spacing_m: DEFAULT_SECONDARY_HALF_SPACING_M,
        }
    }

    /// Total mass of the car M_c + 2M_t + 4M_w, kg.
    pub fn car_mass_kg(&self) -> f64 {
        self.car_body_mass_kg + 2.0 * self.bogie_mass_kg + 4.0 * self.wheelset_mass_kg
    }

    /// Checks every parameter: masses, inertias, stiffnesses and lengths positive and finite,
    /// dampings non-negative and finite, the wheelbase inside the bogie spacing and the outer
    /// wheelsets inside the car.
    pub fn validate(&self) -> Result<(), VehicleError> {
        for (name, v) in [
            ("car_length_m", self.car_length_m),
            ("half_bogie_spacing_m", self.half_bogie_spacing_m),
            ("half_wheelbase_m", self.half_wheelbase_m),
            ("car_body_mass_kg", self.car_body_mass_kg),
            ("car_body_pitch_inertia_kg_m2", self.car_body_pitch_inertia_kg_m2),
            ("car_body_roll_inertia_kg_m2", self.car_body_roll_inertia_kg_m2),
            ("bogie_mass_kg", self.bogie_mass_kg),
            ("bogie_pitch_inertia_kg_m2", self.bogie_pitch_inertia_kg_m2),
            ("bogie_roll_inertia_kg_m2", self.bogie_roll_inertia_kg_m2),
            ("wheelset_mass_kg", self.wheelset_mass_kg),
            ("wheelset_roll_inertia_kg_m2", self.wheelset_roll_inertia_kg_m2),
            ("secondary_stiffness_n_m", self.secondary_stiffness_n_m),
            ("primary_stiffness_n_m", self.primary_stiffness_n_m),
            ("contact_half_spacing_m", self.contact_half_spacing_m),
            ("primary_half_spacing_m", self.primary_half_spacing_m),
            ("secondary_half_spacing_m", self.secondary_half_spacing_m),
        ] {
            positive(name, v)?;
        }
        non_negative("secondary_damping_n_s_m", self.secondary_damping_n_s_m)?;
        non_negative("primary_damping_n_s_m", self.primary_damping_n_s_m)?;
        if self.half_wheelbase_m >= self.half_bogie_spacing_m {
            return Err(VehicleError::Geometry {
                parameter: "half_wheelbase_m",
                reason: "the half wheelbase must be smaller than the half bogie spacing",
            });
        }
        if 2.0 * (self.half_bogie_spacing_m + self.half_wheelbase_m) >= self.car_length_m {
            return Err(VehicleError::Geometry {
                parameter: "car_length_m",
                reason: "the outer wheelsets do not fit inside the car length",
            });
        }
        Ok(())
    }
}

impl Default for CarParams {
    /// The paper's car with the "around axis" reading of the inertia labels.
    fn default() -> Self {
        Self::paper(InertiaLabelReading::AxisWords)
    }
}

impl From<&crate::model::site::train::Train> for CarParams {
    /// Takes the configured values as they stand (the configuration has already applied its
    /// inertia-label reading) and the default lateral spacings, which the configuration lacks.
    /// Yaw inertias are not used: yaw decouples under vertical contact (see the module docs).
    fn from(t: &crate::model::site::train::Train) -> Self {
        Self {
            car_length_m: t.car_length_m,
            half_bogie_spacing_m: t.half_bogie_spacing_m,
            half_wheelbase_m: t.half_wheelbase_m,
            car_body_mass_kg: t.car_body_mass_kg,
            car_body_pitch_inertia_kg_m2: t.car_body_pitch_inertia_kg_m2,
            car_body_roll_inertia_kg_m2: t.car_body_roll_inertia_kg_m2,
            bogie_mass_kg: t.bogie_mass_kg,
            bogie_pitch_inertia_kg_m2: t.bogie_pitch_inertia_kg_m2,
            bogie_roll_inertia_kg_m2: t.bogie_roll_inertia_kg_m2,
            wheelset_mass_kg: t.wheelset_mass_kg,
            wheelset_roll_inertia_kg_m2: t.wheelset_roll_inertia_kg_m2,
            secondary_stiffness_n_m: t.secondary_stiffness_n_m,
            secondary_damping_n_s_m: t.secondary_damping_n_s_m,
            primary_stiffness_n_m: t.primary_stiffness_n_m,
            primary_damping_n_s_m: t.primary_damping_n_s_m,
            contact_half_spacing_m: DEFAULT_CONTACT_HALF_SPACING_M,
            primary_half_spacing_m: DEFAULT_PRIMARY_HALF_SPACING_M,
            secondary_half_spacing_m: DEFAULT_SECONDARY_HALF_SPACING_M,
        }
    }
}

impl From<(&crate::model::site::train::Train, &crate::model::site::track::Track)> for CarParams {
    /// As `From<&Train>`, with the contact half-spacing b0 taken from the configured track.
    fn from(
        (train, track): (&crate::model::site::train::Train, &crate::model::site::track::Track),
    ) -> Self {
        Self { contact_half_spacing_m: track.contact_half_spacing_m, ..Self::from(train) }
    }
}
