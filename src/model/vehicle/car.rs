//! [`Car`]: one validated car with its assembled matrices and contact map; the object the
//! receptance, modal and static-load computations are methods of.

use super::dof::contact_map;
use super::error::VehicleError;
use super::matrices::CarMatrices;
use super::params::CarParams;
use faer::Mat;

/// One car: validated parameters, the 17 × 17 M, C, K and the 8 × 17 contact map T.
#[derive(Debug, Clone)]
pub struct Car {
    params: CarParams,
    matrices: CarMatrices,
    contact_map: Mat<f64>,
}

impl Car {
    /// Validates the parameters and assembles the matrices.
    pub fn new(params: CarParams) -> Result<Self, VehicleError> {
        params.validate()?;
        let matrices = CarMatrices::assemble(&params);
        let contact_map = contact_map(&params);
        Ok(Self { params, matrices, contact_map })
    }

    /// The parameters the car was built from.
    pub fn params(&self) -> &CarParams {
        &self.params
    }

    /// M, C and K (17 × 17, [`super::CarDof`] order).
    pub fn matrices(&self) -> &CarMatrices {
        &self.matrices
    }

    /// The 8 × 17 contact-to-DOF map T ([`super::ContactPoint`] rows, [`super::CarDof`]
    /// columns).
    pub fn contact_map(&self) -> &Mat<f64> {
        &self.contact_map
    }
}
