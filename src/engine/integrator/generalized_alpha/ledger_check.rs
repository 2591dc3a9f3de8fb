//! The ledger diagnostic ([`LedgerCheck`]): the step's work booked by 3-point Gauss along
//! the scheme's interpolant beside the ledger's midpoint booking.

use super::GeneralizedAlpha;
use crate::engine::force::Power;
use crate::engine::{Mechanism, State, Vec3, Workspace, dynamics, rotation};
use serde::Serialize;

/// The ledger diagnostic: on every `every`-th accepted (sub)step the elements' work is
/// booked twice, as the ledger books it — the power at the step's midpoint times the step
/// ([`GeneralizedAlpha::midpoint_power`]) — and by 3-point Gauss along the scheme's own
/// interpolant, `p(τ) = p_n + τh·ν_n + (τh)²((½ − β)a_n + βa_{n+1})`,
/// `ν(τ) = ν_n + τh((1 − γ)a_n + γa_{n+1})` (the step's ends at τ = 0 and 1; the
/// orientation likewise through the exponential map). Both agree for linear elements; where
/// they part, a contact closing or a point changing regime inside the step makes the
/// midpoint's booking miss the path's work, and the difference, times `every`, is what
/// the booking adds to the ledger's error. Where they agree and the ledger still does not
/// close, the error is the scheme's own.
///
/// On `ride_iso_e` (20 s of ride, every 10th step) the ledger's error is the booking's: at
/// 5e-4 s it ends at −0.249 % of the drive work, and the Gauss booking would have
/// dissipated +0.205 % more (−0.044 % left); at 1e-3 s −0.682 % and +0.627 % (−0.055 %
/// left). The midpoint booking stays: it costs one evaluation of `f` a step, Gauss three
/// (two-point Gauss, exact for a linear damper's power, two), and 5e-4 s meets the
/// ledger's 0.5 % bound with it.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct LedgerCheck {
    pub every: u32,
    /// Steps checked.
    pub steps: u64,
    /// Sums over the checked steps [J].
    pub midpoint_dissipated_j: f64,
    pub midpoint_external_j: f64,
    pub gauss_dissipated_j: f64,
    pub gauss_external_j: f64,
    /// (Sub)steps accepted since the last check.
    #[serde(skip)]
    since: u32,
}

/// Gauss–Legendre points on [0, 1] and their weights.
const GAUSS_3: [(f64, f64); 3] = [
    (0.5 - 0.387_298_334_620_741_7, 5.0 / 18.0),
    (0.5, 8.0 / 18.0),
    (0.5 + 0.387_298_334_620_741_7, 5.0 / 18.0),
];

impl GeneralizedAlpha {
    /// Runs the ledger diagnostic ([`LedgerCheck`]) on every `every`-th step (at least 1).
    pub fn with_ledger_check(mut self, every: u32) -> Self {
        self.ledger_check = Some(LedgerCheck {
            every: every.max(1),
            ..LedgerCheck::default()
        });
        self
    }

    /// Books the accepted step from `start` (`aux_n` its `a_n`, `mid` its midpoint power)
    /// into the diagnostic when it runs and the step is due.
    pub(super) fn check_ledger(
        &mut self,
        mech: &Mechanism,
        start: &State,
        aux_n: &[f64],
        h: f64,
        mid: Power,
    ) {
        let Some(check) = self.ledger_check.as_mut() else {
            return;
        };
        check.since += 1;
        if check.since < check.every {
            return;
        }
        check.since = 0;
        let gauss = self.gauss_work(mech, start, aux_n, h);
        let check = self.ledger_check.as_mut().expect("it runs");
        check.steps += 1;
        check.midpoint_dissipated_j += mid.dissipated_w * h;
        check.midpoint_external_j += mid.external_w * h;
        check.gauss_dissipated_j += gauss.dissipated_w;
        check.gauss_external_j += gauss.external_w;
    }

    /// The elements' work over the accepted step from `start` (in `Power`'s fields, W·s) by
    /// 3-point Gauss along the scheme's interpolant ([`LedgerCheck`]), `aux_n` being `a_n`
    /// and `self.aux` already `a_{n+1}`.
    fn gauss_work(&mut self, mech: &Mechanism, start: &State, aux_n: &[f64], h: f64) -> Power {
        let c = self.coefficients;
        let ws = self.mid_ws.get_or_insert_with(|| Workspace::new(mech));
        let mut work = Power::default();
        for (tau, weight) in GAUSS_3 {
            let th = tau * h;
            self.mid.clone_from(start);
            self.mid.t_s = start.t_s + th;
            for (i, (m, s)) in self.mid.bodies.iter_mut().zip(&start.bodies).enumerate() {
                let at = |v: &[f64], k: usize| {
                    Vec3::new(v[6 * i + k], v[6 * i + k + 1], v[6 * i + k + 2])
                };
                let blend =
                    |k: usize, w_new: f64| (1.0 - w_new) * at(aux_n, k) + w_new * at(&self.aux, k);
                // (½ − β)a_n + βa_{n+1} = ½((1 − 2β)a_n + 2βa_{n+1}).
                let (dv, dw) = (0.5 * blend(0, 2.0 * c.beta), 0.5 * blend(3, 2.0 * c.beta));
                m.position_m = s.position_m + th * (s.velocity_mps + th * dv);
                m.orientation =
                    s.orientation * rotation::exp(&(th * (s.angular_velocity_radps + th * dw)));
                m.orientation.renormalize();
                m.velocity_mps = s.velocity_mps + th * blend(0, c.gamma);
                m.angular_velocity_radps = s.angular_velocity_radps + th * blend(3, c.gamma);
            }
            dynamics::evaluate(mech, &self.mid, ws);
            work.dissipated_w += weight * h * ws.power.dissipated_w;
            work.external_w += weight * h * ws.power.external_w;
        }
        work
    }
}
