//! The 17 degrees of freedom of one car, the 8 wheel–rail contact points and the map between
//! them (the paper's "transfer matrix", track-model §5.3).
//!
//! Sign conventions (track-model §1, §5.1): vertical displacements z are positive **downward**;
//! pitch θ is positive when the front (+y) end goes down, so the point at longitudinal offset y
//! moves by z + y·θ; roll φ is positive when the left side goes down, so the point at lateral
//! offset x (left = +x) moves by z + x·φ. Every DOF sits at its body's centre of mass, so the
//! mass matrix is diagonal.

use super::params::CarParams;
use faer::Mat;
use serde::{Deserialize, Serialize};

/// Number of DOFs of one car.
pub const N_CAR_DOF: usize = 17;
/// Number of bogies of one car.
pub const N_BOGIES: usize = 2;
/// Number of wheelsets of one car.
pub const N_WHEELSETS: usize = 4;
/// Number of wheel–rail contact points of one car (4 wheelsets × 2 rails).
pub const N_CAR_CONTACTS: usize = 8;

/// One DOF of the car. Bogies are numbered 0 (front, y = +b) and 1 (rear); wheelsets 0..3 from
/// the front; wheelsets 2j and 2j + 1 belong to bogie j.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum CarDof {
    /// Car-body bounce z_c, m (down positive).
    BodyBounce,
    /// Car-body roll φ_c, rad (left side down positive).
    BodyRoll,
    /// Car-body pitch θ_c, rad (front end down positive).
    BodyPitch,
    /// Bounce of bogie j, m.
    BogieBounce(usize),
    /// Roll of bogie j, rad.
    BogieRoll(usize),
    /// Pitch of bogie j, rad.
    BogiePitch(usize),
    /// Bounce of wheelset k, m.
    WheelsetBounce(usize),
    /// Roll of wheelset k, rad.
    WheelsetRoll(usize),
}

impl CarDof {
    /// All 17 DOFs in index order: body z, roll, pitch; bogie z, roll, pitch (×2); wheelset
    /// z, roll (×4).
    pub fn all() -> [CarDof; N_CAR_DOF] {
        use CarDof::*;
        [
            BodyBounce,
            BodyRoll,
            BodyPitch,
            BogieBounce(0),
            BogieRoll(0),
            BogiePitch(0),
            BogieBounce(1),
            BogieRoll(1),
            BogiePitch(1),
            WheelsetBounce(0),
            WheelsetRoll(0),
            WheelsetBounce(1),
            WheelsetRoll(1),
            WheelsetBounce(2),
            WheelsetRoll(2),
            WheelsetBounce(3),
            WheelsetRoll(3),
        ]
    }

    /// Index of this DOF in the 17-vector, or `None` for a bogie or wheelset number out of
    /// range.
    pub fn index(self) -> Option<usize> {
        use CarDof::*;
        match self {
            BodyBounce => Some(0),
            BodyRoll => Some(1),
            BodyPitch => Some(2),
            BogieBounce(j) if j < N_BOGIES => Some(3 + 3 * j),
            BogieRoll(j) if j < N_BOGIES => Some(4 + 3 * j),
            BogiePitch(j) if j < N_BOGIES => Some(5 + 3 * j),
            WheelsetBounce(k) if k < N_WHEELSETS => Some(9 + 2 * k),
            WheelsetRoll(k) if k < N_WHEELSETS => Some(10 + 2 * k),
            _ => None,
        }
    }

    /// Whether this DOF belongs to a wheelset (the DOFs fixed in the clamped-wheel problem).
    pub fn is_wheelset(self) -> bool {
        matches!(self, CarDof::WheelsetBounce(_) | CarDof::WheelsetRoll(_))
    }
}

/// Index helpers used by the assembly (always in range by construction).
pub(crate) mod idx {
    pub const BODY_Z: usize = 0;
    pub const BODY_ROLL: usize = 1;
    pub const BODY_PITCH: usize = 2;
    pub const fn bogie_z(j: usize) -> usize {
        3 + 3 * j
    }
    pub const fn bogie_roll(j: usize) -> usize {
        4 + 3 * j
    }
    pub const fn bogie_pitch(j: usize) -> usize {
        5 + 3 * j
    }
    pub const fn wheelset_z(k: usize) -> usize {
        9 + 2 * k
    }
    pub const fn wheelset_roll(k: usize) -> usize {
        10 + 2 * k
    }
    /// First wheelset DOF; DOFs `0..FIRST_WHEELSET` are the body and bogies.
    pub const FIRST_WHEELSET: usize = 9;
}

/// The rail a wheel runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RailSide {
    /// Left rail, lateral offset +b0.
    Left,
    /// Right rail, lateral offset −b0.
    Right,
}

impl RailSide {
    /// Both sides in contact-index order (left first).
    pub const BOTH: [RailSide; 2] = [RailSide::Left, RailSide::Right];

    /// +1 for the left rail, −1 for the right rail (the sign of the lateral offset).
    pub fn sign(self) -> f64 {
        match self {
            RailSide::Left => 1.0,
            RailSide::Right => -1.0,
        }
    }
}

/// One wheel–rail contact point of a car.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct ContactPoint {
    /// Wheelset number 0..3 from the front of the car.
    pub wheelset: usize,
    /// The rail the wheel runs on.
    pub side: RailSide,
}

impl ContactPoint {
    /// The 8 contact points in index order: wheelset-major, left before right
    /// (index = 2·wheelset + side).
    pub fn all() -> [ContactPoint; N_CAR_CONTACTS] {
        let mut out = [ContactPoint { wheelset: 0, side: RailSide::Left }; N_CAR_CONTACTS];
        for (i, p) in out.iter_mut().enumerate() {
            *p = ContactPoint { wheelset: i / 2, side: RailSide::BOTH[i % 2] };
        }
        out
    }

    /// Index of this contact point in the 8-vector, or `None` for a wheelset out of range.
    pub fn index(self) -> Option<usize> {
        (self.wheelset < N_WHEELSETS).then(|| {
            2 * self.wheelset
                + match self.side {
                    RailSide::Left => 0,
                    RailSide::Right => 1,
                }
        })
    }
}

/// Longitudinal position of bogie j relative to the car centre, m: +b for bogie 0, −b for 1.
pub fn bogie_offset_m(p: &CarParams, bogie: usize) -> f64 {
    if bogie == 0 {
        p.half_bogie_spacing_m
    } else {
        -p.half_bogie_spacing_m
    }
}

/// Longitudinal position of wheelset k relative to its bogie centre, m: +a for the front one.
pub fn wheelset_offset_in_bogie_m(p: &CarParams, wheelset: usize) -> f64 {
    if wheelset % 2 == 0 {
        p.half_wheelbase_m
    } else {
        -p.half_wheelbase_m
    }
}

/// Longitudinal position of wheelset k relative to the car centre, m: b + a, b − a, −b + a,
/// −b − a.
pub fn wheelset_offset_m(p: &CarParams, wheelset: usize) -> f64 {
    bogie_offset_m(p, wheelset / 2) + wheelset_offset_in_bogie_m(p, wheelset)
}

/// The 8 × 17 contact-to-DOF map T: the downward displacement of contact point (k, side) is
/// z_wk + side·b0·φ_wk, i.e. u_contact = T·q; the generalised force of the contact forces is
/// Tᵀ·f (dimensionless for bounce columns, metres for roll columns).
pub fn contact_map(p: &CarParams) -> Mat<f64> {
    let mut t = Mat::<f64>::zeros(N_CAR_CONTACTS, N_CAR_DOF);
    for (i, c) in ContactPoint::all().iter().enumerate() {
        t[(i, idx::wheelset_z(c.wheelset))] = 1.0;
        t[(i, idx::wheelset_roll(c.wheelset))] = c.side.sign() * p.contact_half_spacing_m;
    }
    t
}
