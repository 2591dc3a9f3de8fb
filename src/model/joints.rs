//! The compliant joints of a vehicle as bushing laws: every joint is one 6-DOF bushing
//! whose locked axes carry the model's lock stiffness and whose free axes carry only what
//! the model puts there (a torsion bar, a damper). Joint frames have z along the joint's
//! axis; revolute joints turn about it, the idler slides along x.

use super::vehicle::JointLockSpec;
use crate::engine::Vec3;
use crate::engine::force::BushingLaw;

impl JointLockSpec {
    fn law(&self, free_translation: [bool; 3], free_rotation: [bool; 3]) -> BushingLaw {
        let pick = |free: [bool; 3], v: f64| {
            Vec3::from_iterator(free.iter().map(|&f| if f { 0.0 } else { v }))
        };
        BushingLaw {
            stiffness_n_per_m: pick(free_translation, self.stiffness_n_per_m),
            damping_ns_per_m: pick(free_translation, self.damping_ns_per_m),
            rot_stiffness_nm_per_rad: pick(free_rotation, self.rot_stiffness_nm_per_rad),
            rot_damping_nms_per_rad: pick(free_rotation, self.rot_damping_nms_per_rad),
            unload_angle_rad: 0.0,
        }
    }

    /// Revolute about z with a spring `k (θ − θ₀)` and damper `c θ̇` on the pin.
    pub fn revolute(
        &self,
        pin_stiffness_nm_per_rad: f64,
        pin_damping_nms_per_rad: f64,
        unload_angle_rad: f64,
    ) -> BushingLaw {
        let mut law = self.law([false; 3], [false, false, true]);
        law.rot_stiffness_nm_per_rad.z = pin_stiffness_nm_per_rad;
        law.rot_damping_nms_per_rad.z = pin_damping_nms_per_rad;
        law.unload_angle_rad = unload_angle_rad;
        law
    }

    /// A pin in a slot: slides along x and turns about z (the idler on its tensioner slide).
    pub fn slide_pin(&self) -> BushingLaw {
        self.law([true, false, false], [false, false, true])
    }

    /// Planar motion in the frame's x–y plane: free along x and y and about z (the half
    /// vehicle's hull on its symmetry plane, with z the lateral axis).
    pub fn planar(&self) -> BushingLaw {
        self.law([true, true, false], [false, false, true])
    }
}
