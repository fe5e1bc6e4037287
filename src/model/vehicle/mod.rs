//! The vehicle: the multi-body metro car and the six-car train as receptances at the wheels
//! (paper §2.1, Eqs. 1–3, Table 3; track-model §5, §6.1).
//!
//! # Model
//!
//! One car is a body and two bogies, each rigid with bounce, pitch and roll, and four wheelsets
//! with bounce and roll: **17 DOF** ([`CarDof`]). Vertical primary springs (one per axle box)
//! and secondary springs (one per bogie side) carry the stiffness and viscous damping of
//! Table 3 ([`CarParams`]). The 8 wheel–rail contact points ([`ContactPoint`]) see the DOFs
//! through the transfer matrix T (z_w ± b0·φ_w), and the wheel receptance is
//! A_wheel(ω) = T·(K + iωC − ω²M)⁻¹·Tᵀ, with U_wheel = −A_wheel·F (contact force positive in
//! compression, wheel displacement positive down, time factor e^{+iωt}). The train
//! ([`TrainModel`]) is block-diagonal in its cars: the paper has no coupler stiffness, all
//! coupling between cars is through the track.
//!
//! # Why 17 of the paper's 27 DOF
//!
//! The paper gives each body and bogie 5 DOF (bounce, pitch, roll, lateral, yaw) and each
//! wheelset 3. Under vertical-only contact the lateral and yaw DOFs drop out:
//! * **Mirror symmetry.** The car is symmetric about its vertical longitudinal plane. Bounce and
//!   pitch are symmetric under the mirror, lateral, yaw and roll antisymmetric, so the linear
//!   equations split exactly into a symmetric (bounce–pitch) and an antisymmetric
//!   (lateral–yaw–roll) block.
//! * **Vertical elements and forces.** The vertical springs and dampers elongate, to first
//!   order, only with vertical motion; lateral translation and yaw do not stretch them, and the
//!   vertical forces they and the contacts apply exert no lateral force and no moment about the
//!   vertical axis. Vertical contact forces thus never excite lateral or yaw motion, and lateral
//!   or yaw motion never changes a vertical wheel displacement.
//! * **Roll.** Roll is antisymmetric like lateral and yaw; it stays coupled to them only through
//!   lateral suspension elements acting at a height above or below the centres of mass, through
//!   wheel–rail creep and contact-angle (conicity, gravitational-stiffness) terms. The paper
//!   gives no lateral stiffnesses, heights or creep, and vertical contact excludes creep, so
//!   these couplings are zero in the paper's model and roll is kept with the vertical DOFs. The
//!   wheelset's third DOF (lateral or yaw) likewise drops out.
//!
//! What remains is 3 + 3 + 3 + 4·2 = 17 DOF per car, exact for the wheel–rail vertical problem.
//! Roll is excited only when the left and right contact forces differ (independent roughness
//! phases per wheel, paper Eq. 8).
//!
//! # Parameters not in the paper
//!
//! The reading of Table 3's contradictory inertia labels ([`InertiaLabelReading`], default: the
//! "around axis" words) and the lateral half-spacings of the contacts, primary and secondary
//! springs (b0 = 0.7465 m, b1 = b2 = 1.0 m by default) are parameters ([`CarParams::paper`],
//! [`DEFAULT_CONTACT_HALF_SPACING_M`] …).
//!
//! # ω = 0
//!
//! The free car has five zero-frequency modes ([`ModalSummary`]), so A_wheel ~ 1/ω² as ω → 0.
//! Every receptance rejects ω = 0 with [`VehicleError::ZeroFrequency`]; the static wheel loads
//! ([`Car::static_wheel_loads_n`], [`TrainModel::static_wheel_loads_n`]) are the separate
//! ω_F = 0 term of the paper's Eq. 17.
//!
//! # Files
//!
//! `params` (parameters, defaults, validation, conversions from the configuration), `dof` (DOF
//! and contact numbering, the contact map T), `matrices` (M, C, K assembly), `car` (the
//! validated car), `receptance` (D(ω), A_c, A_wheel), `modal` (free and clamped-wheel modes),
//! `static_load` (P0), `hertz` (linearised contact stiffness), `half_vehicle` (the independent
//! 10-DOF check of track-model §5.1), `train` (block-diagonal train and wheel coordinates),
//! `dynamic_stiffness` (shared LU and eigen steps), `error`.

mod car;
mod dof;
mod dynamic_stiffness;
mod error;
mod half_vehicle;
mod hertz;
mod matrices;
mod modal;
mod params;
mod receptance;
mod static_load;
mod train;

pub use car::Car;
pub use dof::{
    bogie_offset_m, contact_map, wheelset_offset_in_bogie_m, wheelset_offset_m, CarDof,
    ContactPoint, RailSide, N_BOGIES, N_CAR_CONTACTS, N_CAR_DOF, N_WHEELSETS,
};
pub use error::VehicleError;
pub use half_vehicle::{HalfVehicle, HalfVehicleParams, N_HALF_DOF, N_HALF_WHEELS};
pub use hertz::{
    hertz_compression, hertz_stiffness, hertz_stiffness_checked, PAPER_CONTACT_CONSTANT_M_N23,
};
pub use matrices::CarMatrices;
pub use modal::{ModalSummary, Mode};
pub use params::{
    CarParams, InertiaLabelReading, DEFAULT_CONTACT_HALF_SPACING_M, DEFAULT_PRIMARY_HALF_SPACING_M,
    DEFAULT_SECONDARY_HALF_SPACING_M,
};
pub use static_load::GRAVITY_M_S2;
pub use train::{TrainModel, WheelCoordinate};

#[cfg(test)]
mod tests;
