//! The metro train as the model takes it (§2.1, Table 3, §3.1): identical cars of one body, two
//! bogies and four wheelsets, with suspension, inertias, geometry, contact constant and speed.
//! Plain SI data; `config::train` reads and checks it.

/// How Table 3's contradictory inertia labels were read (track-model §7.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InertiaLabelReading {
    /// Trust the words "around x/y/z-axis" (x lateral, y along track, z up).
    AxisWords,
    /// Trust the symbol subscripts.
    Subscripts,
}

/// The train.
#[derive(Debug, Clone, PartialEq)]
pub struct Train {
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
    pub inertia_label_reading: InertiaLabelReading,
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

impl Train {
    /// Speed, m/s.
    pub fn speed_m_s(&self) -> f64 {
        self.speed_km_h / 3.6
    }
    /// Mass of one car, kg.
    pub fn car_mass_kg(&self) -> f64 {
        self.car_body_mass_kg + 2.0 * self.bogie_mass_kg + 4.0 * self.wheelset_mass_kg
    }
    /// Linearised Hertz stiffness k_H = 3·P0^(1/3)/(2G), N/m.
    pub fn hertz_stiffness_n_m(&self) -> f64 {
        1.5 * self.static_wheel_load_n.cbrt() / self.wheel_rail_contact_constant_m_n23
    }
}
