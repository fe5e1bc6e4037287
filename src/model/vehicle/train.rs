//! The train: a list of cars coupled only through the track (the paper gives no coupler
//! stiffness, track-model §5.4), so its wheel receptance is block-diagonal, one 8 × 8 block per
//! car, with the wheel coordinates along the track.
//!
//! Layout: the train runs towards +y. Car 0 leads, centred at y = 0; each next car is centred
//! half its length plus half the previous car's length further back, so identical cars of
//! length l are centred at −l·c. A car's wheelsets sit at b + a, b − a, −b + a and −b − a from its
//! centre (paper: +7.4, +5.2, −5.2, −7.4 m; 4.2 m across a coupler). Wheels are numbered
//! car-major, then wheelset, then left before right; the paper's 6 cars give 48 wheels.

use super::car::Car;
use super::dof::{wheelset_offset_m, ContactPoint, RailSide, N_CAR_CONTACTS};
use super::error::VehicleError;
use super::params::CarParams;
use crate::model::C64;
use faer::Mat;

/// Where one wheel of the train is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelCoordinate {
    /// Car number, 0 = leading car.
    pub car: usize,
    /// Wheelset number in its car, 0..3 from the front.
    pub wheelset: usize,
    /// The rail the wheel runs on.
    pub side: RailSide,
    /// Along-track position y relative to the leading car's centre, m (+y = direction of
    /// travel; add the train's position for the absolute coordinate).
    pub y_m: f64,
    /// Lateral position of the contact, m (+b0 left, −b0 right).
    pub lateral_m: f64,
}

/// A train of cars.
#[derive(Debug, Clone)]
pub struct TrainModel {
    cars: Vec<Car>,
    car_centres_m: Vec<f64>,
    wheels: Vec<WheelCoordinate>,
    /// For each car, the index of the first car with identical parameters (receptance reuse).
    same_as: Vec<usize>,
}

impl TrainModel {
    /// A train of the given cars, leading car first. An empty list is a valid train with no
    /// wheels.
    pub fn new(cars: Vec<CarParams>) -> Result<Self, VehicleError> {
        let cars = cars.into_iter().map(Car::new).collect::<Result<Vec<_>, _>>()?;
        let mut car_centres_m = Vec::with_capacity(cars.len());
        let mut wheels = Vec::with_capacity(cars.len() * N_CAR_CONTACTS);
        let mut same_as = Vec::with_capacity(cars.len());
        let mut centre = 0.0;
        for (c, car) in cars.iter().enumerate() {
            let p = car.params();
            if c > 0 {
                centre -= 0.5 * (cars[c - 1].params().car_length_m + p.car_length_m);
            }
            car_centres_m.push(centre);
            same_as.push(cars[..c].iter().position(|o| o.params() == p).unwrap_or(c));
            for point in ContactPoint::all() {
                wheels.push(WheelCoordinate {
                    car: c,
                    wheelset: point.wheelset,
                    side: point.side,
                    y_m: centre + wheelset_offset_m(p, point.wheelset),
                    lateral_m: point.side.sign() * p.contact_half_spacing_m,
                });
            }
        }
        Ok(Self { cars, car_centres_m, wheels, same_as })
    }

    /// `n_cars` identical cars.
    pub fn uniform(car: CarParams, n_cars: usize) -> Result<Self, VehicleError> {
        Self::new(vec![car; n_cars])
    }

    /// The configured train: `n_cars` identical cars from the train and track configuration
    /// (lateral spring spacings at their defaults, b0 from the track).
    pub fn from_site(
        train: &crate::model::site::train::Train,
        track: &crate::model::site::track::Track,
    ) -> Result<Self, VehicleError> {
        let n = usize::try_from(train.n_cars).map_err(|_| VehicleError::Geometry {
            parameter: "n_cars",
            reason: "too many cars for this platform",
        })?;
        Self::uniform(CarParams::from((train, track)), n)
    }

    /// The cars, leading first.
    pub fn cars(&self) -> &[Car] {
        &self.cars
    }

    /// Along-track position of each car centre, m (car 0 at 0).
    pub fn car_centres_m(&self) -> &[f64] {
        &self.car_centres_m
    }

    /// The wheels in receptance order (8 per car).
    pub fn wheels(&self) -> &[WheelCoordinate] {
        &self.wheels
    }

    /// Number of wheels, 8 per car.
    pub fn n_wheels(&self) -> usize {
        self.wheels.len()
    }

    /// The 8 × 8 wheel receptance of each car at ω (rad/s), m/N; identical cars are computed
    /// once. Errors on ω = 0 and non-finite ω even for an empty train.
    pub fn car_receptances(&self, omega_rad_s: f64) -> Result<Vec<Mat<C64>>, VehicleError> {
        super::error::check_omega(omega_rad_s)?;
        let mut blocks: Vec<Mat<C64>> = Vec::with_capacity(self.cars.len());
        for (c, car) in self.cars.iter().enumerate() {
            let block = if self.same_as[c] < c {
                blocks[self.same_as[c]].clone()
            } else {
                car.wheel_receptance(omega_rad_s)?
            };
            blocks.push(block);
        }
        Ok(blocks)
    }

    /// The train's wheel receptance A_V(ω) = blockdiag(car 0 … car n−1), dense
    /// (8n × 8n, [`Self::wheels`] order), m/N: U_wheel = −A_V·F. Errors on ω = 0 and
    /// non-finite ω.
    pub fn wheel_receptance(&self, omega_rad_s: f64) -> Result<Mat<C64>, VehicleError> {
        let blocks = self.car_receptances(omega_rad_s)?;
        let n = self.n_wheels();
        let mut a = Mat::<C64>::zeros(n, n);
        for (c, block) in blocks.iter().enumerate() {
            let o = c * N_CAR_CONTACTS;
            for i in 0..N_CAR_CONTACTS {
                for j in 0..N_CAR_CONTACTS {
                    a[(o + i, o + j)] = block[(i, j)];
                }
            }
        }
        Ok(a)
    }

    /// Static compressive wheel loads P0 (N) in [`Self::wheels`] order, for gravitational
    /// acceleration `g_m_s2` (m/s²): the separate ω_F = 0 term.
    pub fn static_wheel_loads_n(&self, g_m_s2: f64) -> Result<Vec<f64>, VehicleError> {
        super::error::positive("g_m_s2", g_m_s2)?;
        let mut out = Vec::with_capacity(self.n_wheels());
        for car in &self.cars {
            out.extend_from_slice(&car.static_wheel_loads_n(g_m_s2)?);
        }
        Ok(out)
    }
}
