//! The deformable flesh (paper §2.2–3): per coated link an [`Element`] of damped radial
//! cylinders (radial stiffness layer), propagation zones and modes (propagation layer) and a
//! B-spline skin (skin layer); and the automatic coating of a URDF skeleton.
//!
//! Fixed parameters live in [`Flesh`] (part of the `Model`); lengths and rates of every
//! cylinder, in one flat array across elements, live in the state ([`FleshState`]).

pub mod coating;
pub mod collada;
pub mod element;
pub mod mesh_io;
pub mod skin;
pub mod spring;

pub use element::{CoatSource, Element, PropagationMode};
pub use skin::{SkinMesh, SkinResolution, Surface, Tessellator};
pub use spring::{FleshIntegrator, Propagator, SpringParams};

/// Every element of a model.
#[derive(Clone, Debug, Default)]
pub struct Flesh {
    pub elements: Vec<Element>,
    /// Total number of cylinders (length of the per-cylinder state arrays).
    pub cylinders: usize,
    /// Frame pairs `(a, b)`, `a < b`, sorted, never tested against each other although the
    /// self-collision setting allows it: their geometries interleave at rest (see `coat`).
    pub ignored_pairs: Vec<(usize, usize)>,
}

/// The changing part of the flesh: each cylinder's length (m) and rate (m/s).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FleshState {
    pub length: Vec<f64>,
    pub rate: Vec<f64>,
}

impl Flesh {
    /// Every cylinder at rest.
    pub fn rest_state(&self) -> FleshState {
        let mut length = Vec::with_capacity(self.cylinders);
        for e in &self.elements {
            length.extend_from_slice(&e.rest);
        }
        FleshState {
            rate: vec![0.0; length.len()],
            length,
        }
    }

    /// Whether the coating left frames `a` and `b` untested against each other.
    pub fn ignores(&self, a: usize, b: usize) -> bool {
        self.ignored_pairs
            .binary_search(&(a.min(b), a.max(b)))
            .is_ok()
    }

    pub fn element_of_link(&self, link: &str) -> Option<&Element> {
        self.elements.iter().find(|e| e.link == link)
    }
}

/// Per-element propagators for the current step size, recomputed only when it changes.
#[derive(Clone, Debug, Default)]
pub struct FreeUpdate {
    dt: f64,
    props: Vec<Propagator>,
    method: FleshIntegrator,
}

impl FreeUpdate {
    pub fn new(flesh: &Flesh) -> Self {
        Self {
            dt: f64::NAN,
            props: flesh.elements.iter().map(|e| e.propagator(1.0)).collect(),
            method: FleshIntegrator::ClosedForm,
        }
    }

    pub fn with_method(flesh: &Flesh, method: FleshIntegrator) -> Self {
        Self {
            method,
            ..Self::new(flesh)
        }
    }

    /// Step 2 of the paper's iteration: every cylinder follows its exact free motion over `dt`
    /// under the radial force `force` (N, one per cylinder, + outward; empty: none); or
    /// `method`'s fixed-step approximation of it.
    pub fn advance(&mut self, flesh: &Flesh, state: &mut FleshState, force: &[f64], dt: f64) {
        self.advance_some(flesh, state, force, dt, &[], &[]);
    }

    /// [`Self::advance`] for the elements `awake` flags (empty: all); the others are left as
    /// they are. In an element `resting` flags (empty: none), with no force, the cylinders
    /// exactly at rest are skipped: they would stay exactly there. Returns how many cylinders
    /// were updated.
    pub fn advance_some(
        &mut self,
        flesh: &Flesh,
        state: &mut FleshState,
        force: &[f64],
        dt: f64,
        awake: &[bool],
        resting: &[bool],
    ) -> u64 {
        if self.method == FleshIntegrator::ClosedForm && dt != self.dt {
            for (p, e) in self.props.iter_mut().zip(&flesh.elements) {
                *p = e.propagator(dt);
            }
            self.dt = dt;
        }
        let mut updated = 0;
        for (k, (e, p)) in flesh.elements.iter().zip(&self.props).enumerate() {
            if !awake.get(k).copied().unwrap_or(true) {
                continue;
            }
            let r = e.offset..e.offset + e.cylinders();
            let f = force.get(r.clone()).unwrap_or(&[]);
            if !(f.is_empty() && resting.get(k).copied().unwrap_or(false)) {
                self.advance_run(e, p, dt, 0..e.cylinders(), state, f);
                updated += e.cylinders() as u64;
                continue;
            }
            // The runs of moving cylinders, each as one straight loop.
            let o = r.start;
            let moving =
                |s: &FleshState, i: usize| s.length[o + i] != e.rest[i] || s.rate[o + i] != 0.0;
            let mut i = 0;
            while i < e.cylinders() {
                if !moving(state, i) {
                    i += 1;
                    continue;
                }
                let start = i;
                while i < e.cylinders() && moving(state, i) {
                    i += 1;
                }
                self.advance_run(e, p, dt, start..i, state, &[]);
                updated += (i - start) as u64;
            }
        }
        updated
    }

    /// Cylinders `run` (indices within element `e`) over `dt`.
    fn advance_run(
        &self,
        e: &Element,
        p: &Propagator,
        dt: f64,
        run: std::ops::Range<usize>,
        state: &mut FleshState,
        f: &[f64],
    ) {
        let g = e.offset + run.start..e.offset + run.end;
        if self.method == FleshIntegrator::ClosedForm {
            spring::advance_all(
                p,
                1.0 / e.spring.stiffness,
                &e.rest[run.clone()],
                &mut state.length[g.clone()],
                &mut state.rate[g],
                f,
                &e.weight[run],
            );
        } else {
            spring::advance_all_explicit(
                self.method,
                &e.spring,
                dt,
                &e.rest[run.clone()],
                &mut state.length[g.clone()],
                &mut state.rate[g],
                f,
                &e.weight[run],
            );
        }
    }
}
