//! The analytic chain models (docs/src/physics/formulation.md) for a model's shoe and link data: which
//! link axis and which inertia each model takes, and the report of all of them.
//!
//! Vertical bending (X–Z): the link's normal stiffness (y), its pin stiffness (z) and the
//! pin-axis inertia. Lateral bending (X–Y): the lateral (pin-axis) stiffness, the
//! rotational stiffness about the shoe normal and the normal-axis inertia. Torsion: the
//! rotational stiffness about the track axis and the inertia along it.

use super::track::{LinkSpec, ShoeSpec};
use crate::analytic::{self, DiscreteChain};
use crate::output::{AnalyticReport, AnalyticSpan};

/// A span the models are built for.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainSpan {
    pub index: usize,
    pub shoes: usize,
    /// Shoes of the discrete vertical model of the span.
    pub model_shoes: usize,
    pub length_m: f64,
    /// Length the string model uses (the rig's effective length, a vehicle's span length).
    pub string_length_m: f64,
    pub tension_n: f64,
}

/// Shoe and link data of a track.
#[derive(Debug, Clone, Copy)]
pub struct ChainModels<'a> {
    pub shoe: &'a ShoeSpec,
    pub link: &'a LinkSpec,
}

impl ChainModels<'_> {
    fn discrete(
        &self,
        shoes: usize,
        k: f64,
        kt: f64,
        inertia: f64,
        tension_n: f64,
    ) -> DiscreteChain {
        DiscreteChain {
            shoes,
            pitch_m: self.shoe.pitch_m,
            mass_kg: self.shoe.mass_kg,
            inertia_kg_m2: inertia,
            k_trans_n_per_m: k,
            k_rot_nm_per_rad: kt,
            tension_n,
            supports: Vec::new(),
        }
    }

    /// Discrete vertical-bending model of `shoes` shoes.
    pub fn discrete_vertical(&self, shoes: usize, tension_n: f64) -> DiscreteChain {
        let (l, i) = (self.link, &self.shoe.inertia_kg_m2);
        self.discrete(
            shoes,
            l.stiffness_n_per_m.y,
            l.rot_stiffness_nm_per_rad.z,
            i.pin,
            tension_n,
        )
    }

    /// Discrete lateral-bending model of `shoes` shoes, no support springs.
    pub fn discrete_lateral(&self, shoes: usize, tension_n: f64) -> DiscreteChain {
        let (l, i) = (self.link, &self.shoe.inertia_kg_m2);
        self.discrete(
            shoes,
            l.stiffness_n_per_m.z,
            l.rot_stiffness_nm_per_rad.y,
            i.normal,
            tension_n,
        )
    }

    /// All models: vertical bending per span, lateral bending and torsion over the whole
    /// run of `run_shoes` shoes, `run_length_m` long, at `run_tension_n`.
    pub fn report(
        &self,
        spans: &[ChainSpan],
        run_shoes: usize,
        run_length_m: f64,
        run_tension_n: f64,
    ) -> AnalyticReport {
        let bending_branch = |c: DiscreteChain, n: usize| {
            c.frequencies_hz()
                .into_iter()
                .take(n.saturating_sub(1))
                .collect::<Vec<_>>()
        };
        let density = self.shoe.mass_kg / self.shoe.pitch_m;
        let spans = spans
            .iter()
            .map(|s| AnalyticSpan {
                index: s.index,
                shoes: s.shoes,
                model_shoes: s.model_shoes,
                length_m: s.length_m,
                tension_n: s.tension_n,
                string_length_m: s.string_length_m,
                string_density_kg_per_m: density,
                string_hz: analytic::string_hz(
                    s.string_length_m,
                    s.tension_n,
                    density,
                    s.shoes.saturating_sub(1),
                ),
                discrete_vertical_hz: bending_branch(
                    self.discrete_vertical(s.model_shoes, s.tension_n),
                    s.shoes,
                ),
            })
            .collect();
        let n = run_shoes;
        let (kt_roll, i_roll) = (
            self.link.rot_stiffness_nm_per_rad.x,
            self.shoe.inertia_kg_m2.along_track,
        );
        let ej = analytic::chain_bending_stiffness_n_m2(
            self.link.rot_stiffness_nm_per_rad.y,
            self.shoe.pitch_m,
        );
        AnalyticReport {
            spans,
            torsion_shaft_hz: analytic::torsion_shaft_hz(kt_roll, i_roll, n, n.saturating_sub(2)),
            torsion_chain_hz: analytic::torsion_chain_hz(kt_roll, i_roll, n),
            torsion_on_wheels_hz: Vec::new(),
            beam_hz: analytic::beam_hz(
                run_length_m,
                ej,
                density,
                run_tension_n,
                n.saturating_sub(1),
            ),
            beam_ej_n_m2: ej,
            discrete_lateral_hz: bending_branch(self.discrete_lateral(n, run_tension_n), n),
        }
    }
}
