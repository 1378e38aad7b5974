//! Building a world: every body loaded, placed and coated, with its fixed contact geometry
//! (envelopes, spring trees, boxes); obstacles from the scene.

use super::control::{joint_control, one_dof_joint};
use super::*;
use crate::flesh::coating::CoatError;
use crate::model::ModelError;

/// Why a world (or a body added to one) could not be built.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    #[error(transparent)]
    Scene(#[from] SceneError),
    #[error(transparent)]
    Model(#[from] ModelError),
    #[error(transparent)]
    Coat(#[from] CoatError),
}

/// What every body of a world is built with (kept for the bodies added later).
#[derive(Clone, Copy, Debug)]
pub struct BodySettings {
    pub gravity: Vec3,
    pub integrator: Integrator,
    pub flesh_integrator: crate::flesh::FleshIntegrator,
    /// The nominal step, s (the joint-limit springs are tuned to it).
    pub dt: f64,
}

impl World {
    /// Build a world from a scene file: load, place and coat every body, build obstacles.
    pub fn from_scene(path: &Path) -> Result<World, BuildError> {
        World::new(&SceneFile::read(path)?)
    }

    /// Build a world from a scene (read from a file or made in memory), checked first.
    pub fn new(scene: &SceneFile) -> Result<World, BuildError> {
        World::new_sharing(scene, &mut CoatCache::new())
    }

    /// [`World::new`], taking the coated models from `coated` where an earlier build made
    /// them from the same inputs (and adding its own): a bench that builds a scene twice,
    /// once to find where to place it, coats it once.
    pub(crate) fn new_sharing(
        scene: &SceneFile,
        coated: &mut CoatCache,
    ) -> Result<World, BuildError> {
        scene.check()?;
        let shared = BodySettings {
            gravity: Vec3::from(scene.gravity),
            integrator: scene.integrator,
            flesh_integrator: scene.flesh_integrator,
            dt: scene.dt,
        };
        let mut warnings = Vec::new();
        let mut bodies = Vec::new();
        for (i, b) in scene.bodies.iter().enumerate() {
            bodies.push(Robot::build(
                b,
                i,
                &scene.origin,
                &shared,
                &mut warnings,
                Some(&mut *coated),
            )?);
        }
        let mut obstacles = Vec::new();
        for (i, o) in scene.obstacles.iter().enumerate() {
            let shape = scene.obstacle_shape(i)?;
            let pose = Pose::from_xyz_rpy(o.position, o.rpy);
            obstacles.push(ObstacleEntry {
                name: o.name.clone(),
                solid: Obstacle::new(&shape, &pose).map_err(|e| SceneError {
                    file: scene.origin.clone(),
                    key: format!("obstacle[{i}] ('{}')", o.name),
                    msg: e.to_string(),
                })?,
                path: ObstaclePath {
                    velocity: Vec3::from(o.velocity),
                    amplitude: Vec3::from(o.amplitude),
                    frequency: o.frequency,
                    static_friction: o.static_friction.unwrap_or(o.friction),
                    ..ObstaclePath::fixed(pose, o.friction)
                },
            });
        }
        let springs: usize = bodies.iter().map(|b| b.model.flesh.cylinders).sum();
        let mut world = World {
            bodies,
            obstacles,
            options: StepOptions::of(scene),
            dt_now: scene.dt,
            t: 0.0,
            duration: scene.duration,
            // Room for one contact per spring, and one flesh contact per spring, from the start:
            // the lists then do not grow (allocate) inside the stepping loop when a collision
            // first brings that many.
            contacts: Vec::with_capacity(springs),
            flesh_contacts: Vec::with_capacity(springs),
            warnings,
            stats: Stats {
                dt_min: f64::INFINITY,
                ..Stats::default()
            },
            broad: BroadPhase::default(),
            leaves: Vec::new(),
            welded: Vec::new(),
            boxes: Vec::new(),
            candidates: Vec::with_capacity(springs),
            narrow_jobs: Vec::new(),
            narrow: Default::default(),
            narrow_home: Vec::new(),
            helper: None,
            onsets: Vec::new(),
            bounded: Vec::new(),
            shared,
            timers: None,
            obstacle_motion: Vec::new(),
            obstacle_power: 0.0,
            lift_work: 0.0,
            saved_t: 0.0,
            saved_obstacle_power: 0.0,
            saved_contacts: Vec::with_capacity(springs),
            saved_flesh_contacts: Vec::with_capacity(springs),
            hold: 0,
            drift: 0.0,
            drift_min: 0.0,
        };
        world.size_sticks();
        world.index_leaves();
        if !world.options.lod {
            world.set_level_of_detail(false);
        }
        // The contacts, forces and energy of the initial state.
        world.detect(0.0);
        Ok(world)
    }

    /// The broad phase's leaves: every element that can touch something (not those the
    /// coating says never collide), then every bounded obstacle; and room for their boxes and
    /// contacts, so that the stepping loop does not allocate.
    pub(super) fn index_leaves(&mut self) {
        self.leaves.clear();
        self.welded.clear();
        for (bi, b) in self.bodies.iter().enumerate() {
            for (ei, e) in b.model.flesh.elements.iter().enumerate() {
                if e.collides {
                    self.leaves.push((bi, ei));
                    self.welded.push(b.model.frames[e.frame].body.is_none());
                }
            }
        }
        self.bounded = (0..self.obstacles.len())
            .filter(|&k| self.obstacles[k].solid.aabb.is_some())
            .collect();
        let n = self.leaves.len() + self.bounded.len();
        self.boxes.resize(
            n,
            Aabb {
                min: Vec3::zeros(),
                max: Vec3::zeros(),
            },
        );
        // Room for one contact per spring, and one flesh contact per spring.
        let springs: usize = self.bodies.iter().map(|b| b.model.flesh.cylinders).sum();
        for v in [&mut self.contacts, &mut self.saved_contacts] {
            v.reserve(springs.saturating_sub(v.len()));
        }
        for v in [&mut self.flesh_contacts, &mut self.saved_flesh_contacts] {
            v.reserve(springs.saturating_sub(v.len()));
        }
        self.candidates
            .reserve(springs.saturating_sub(self.candidates.len()));
        self.onsets
            .reserve(springs.saturating_sub(self.onsets.len()));
        // Room for every facet of the largest envelope along one spring.
        let facets = (self.bodies.iter())
            .flat_map(|b| b.shape.envelope.iter().map(Vec::len))
            .max()
            .unwrap_or(0);
        // Both ways of every pair of elements, capped (a scene of many elements has far fewer
        // pairs near each other); past the cap, or past `springs` hits in a part, a buffer grows
        // once and keeps its capacity.
        let m = self.leaves.len();
        let jobs = (m * m.saturating_sub(1)).min(1 << 17);
        self.narrow_jobs
            .reserve(jobs.saturating_sub(self.narrow_jobs.len()));
        // The parts alternate over the leaves; each keeps facets for its elements' springs.
        let mut per_part = [0usize; 2];
        self.narrow_home = (self.bodies.iter())
            .map(|b| vec![(0, 0); b.model.flesh.elements.len()])
            .collect();
        for (k, &(bi, ei)) in self.leaves.iter().enumerate() {
            let part = k % 2;
            let base = per_part[part] * narrow::SLOTS_PER_SPRING;
            self.narrow_home[bi][ei] = (part as u8, base as u32);
            per_part[part] += self.bodies[bi].model.flesh.elements[ei].cylinders();
        }
        for (s, springs) in self.narrow.iter_mut().zip(per_part) {
            s.reset_slots(springs);
            s.near.reserve(facets.saturating_sub(s.near.len()));
            s.candidates
                .reserve(springs.saturating_sub(s.candidates.len()));
            let seg = &mut s.segment;
            seg.facets.reserve(facets.saturating_sub(seg.facets.len()));
            seg.hits.reserve(facets.saturating_sub(seg.hits.len()));
            s.hits.reserve(springs.saturating_sub(s.hits.len()));
            s.pushes.reserve(springs.saturating_sub(s.pushes.len()));
        }
    }

    /// A robot spawned between steps, coated as a scene's body would be (its name must be
    /// new): returns its index and the warnings its loading gave. The contacts, forces and
    /// energies are found again at the current state, as after any change from outside.
    pub fn add_body(&mut self, spec: &BodySpec) -> Result<(usize, Vec<String>), BuildError> {
        let origin = format!("spawned body '{}'", spec.name);
        let i = self.bodies.len();
        if self.bodies.iter().any(|b| b.name == spec.name) {
            return Err(SceneError {
                file: origin,
                key: "name".into(),
                msg: "a body has this name already".into(),
            }
            .into());
        }
        spec.check(i, &origin)?;
        let mut warnings = Vec::new();
        let mut body = Robot::build(spec, i, &origin, &self.shared, &mut warnings, None)?;
        body.now.state.t = self.t;
        self.bodies.push(body);
        self.size_sticks();
        self.index_leaves();
        if !self.options.lod {
            self.set_level_of_detail(false);
        } else {
            self.detect(0.0);
        }
        Ok((i, warnings))
    }

    /// Deletes the body named `name` between steps (the others' indices shift down); false if
    /// there is none. Its contacts go with it.
    pub fn remove_body(&mut self, name: &str) -> bool {
        let Some(i) = self.bodies.iter().position(|b| b.name == name) else {
            return false;
        };
        self.bodies.remove(i);
        // The stick points name bodies by index.
        for b in &mut self.bodies {
            b.now.stick_flesh.fill(Default::default());
        }
        self.index_leaves();
        self.detect(0.0);
        true
    }
}

impl World {
    /// Where any body or obstacle has friction, every body's cylinders get room for their
    /// stick points (see `sticking`); else none, and a step copies nothing for them.
    fn size_sticks(&mut self) {
        let frictional = self
            .bodies
            .iter()
            .any(|b| b.element_friction.iter().any(|f| f.stat > 0.0))
            || self.obstacles.iter().any(|o| o.path.static_friction > 0.0);
        if !frictional {
            return;
        }
        for b in &mut self.bodies {
            let n = b.model.flesh.cylinders;
            for s in [&mut b.now, &mut b.saved] {
                s.stick_obstacle.resize(n, Default::default());
                s.stick_flesh.resize(n, Default::default());
            }
        }
    }
}

impl Robot {
    /// Body `i` of a scene (`origin` names the scene in messages): its URDF loaded, placed and
    /// coated, its initial state and inputs set, its contact geometry built. Warnings go to
    /// `warnings`.
    pub(super) fn build(
        b: &BodySpec,
        i: usize,
        origin: &str,
        shared: &BodySettings,
        warnings: &mut Vec<String>,
        coated: Option<&mut CoatCache>,
    ) -> Result<Robot, BuildError> {
        let key = |k: &str| format!("body[{i}] ('{}').{k}", b.name);
        let serr = |k: &str, msg: String| SceneError {
            file: origin.to_string(),
            key: key(k),
            msg,
        };
        let mut model = match coated {
            Some(cache) => cached_coated_model(b, shared, warnings, cache)?,
            None => coated_model(b, shared, warnings)?,
        };
        for (n, x) in &b.armature {
            let j = one_dof_joint(&model, "armature", n, &serr)?;
            model.bodies[j].armature = *x;
        }
        let (mut state, mut inputs) = initial_state(b, &model, &serr)?;
        if b.joint_limits {
            // Started past a limit, a joint's limit spring would hold the whole overshoot's
            // energy (go1's calves at q = 0 are 0.89 rad past theirs): it starts on the limit,
            // as the stops put it there on the first step. Said when `q0` asked for it.
            model.put_within_limits(state.q.as_mut_slice(), |j, q, on| {
                if b.q0.contains_key(&j.joint) {
                    warnings.push(format!(
                        "{}: joint '{}' starts at {q}, outside its limits [{}, {}]: started \
                         at {on}",
                        key("q0"),
                        j.joint,
                        j.limits.lower,
                        j.limits.upper
                    ));
                }
            });
        }
        let control = joint_control(b, &model, &state, shared.dt, &serr, warnings)?;
        let forces = timed_forces(b, &model, &serr)?;
        inputs.f_ext = vec![Force::ZERO; model.bodies.len()];
        inputs.f_ext_world = vec![Force::ZERO; model.bodies.len()];
        inputs.f_ext_world_rate = vec![Force::ZERO; model.bodies.len()];
        let shape = BodyShape::of(&model).map_err(|(link, m)| SceneError {
            file: origin.to_string(),
            key: format!("body[{i}] ('{}')", b.name),
            msg: format!("link '{link}': its flesh envelope is not a valid mesh: {m}"),
        })?;
        let elements = &model.flesh.elements;
        let (n_el, n) = (elements.len(), model.flesh.cylinders);
        // A fine element of an automatic-resolution pair starts unused (and asleep).
        let in_use: Vec<bool> = elements
            .iter()
            .map(|e| !matches!(e.variant, Variant::Fine(_)))
            .collect();
        let now = BodyState {
            prev_len: state.flesh.length.clone(),
            state,
            inputs: inputs.clone(),
            energy: BodyEnergy::default(),
            in_contact: false,
            awake: in_use.clone(),
            touched: vec![false; n_el],
            locked: vec![false; n],
            stick_obstacle: Vec::new(),
            stick_flesh: Vec::new(),
            stick_epoch: 0,
        };
        Ok(Robot {
            name: b.name.clone(),
            torque: inputs.tau.clone(),
            applied: inputs.tau.clone(),
            self_collision: b.self_collision,
            element_friction: elements
                .iter()
                .map(|e| {
                    let kinetic = e.friction.unwrap_or(b.friction);
                    let stat = e
                        .static_friction
                        .or(e.friction)
                        .unwrap_or(b.static_friction.unwrap_or(b.friction));
                    sticking::Coefficients {
                        kinetic,
                        stat: stat.max(kinetic),
                    }
                })
                .collect(),
            joint_limits: b.joint_limits,
            forces,
            stepper: Stepper::with_control(&model, shared.integrator, control),
            free: FreeUpdate::with_method(&model.flesh, shared.flesh_integrator),
            scratch: BodyScratch {
                kinematics: Scratch::new(&model),
                impulses: Impulses::new(&model),
                propagate: vec![0.0; elements.iter().map(|e| e.cylinders()).max().unwrap_or(0)],
                start_pose: vec![Pose::IDENTITY; n_el],
                momentum_at_start: None,
                q_lift: nalgebra::DVector::zeros(model.nq),
                dq_lift: nalgebra::DVector::zeros(model.nv),
                resting: vec![false; n_el],
                damping_load: vec![0.0; model.bodies.len()],
                free_links: vec![Default::default(); model.bodies.len()],
                twist_world: vec![Default::default(); model.bodies.len()],
                onset: vec![Force::ZERO; model.bodies.len()],
                onset_budget: 0.0,
            },
            shape,
            active: in_use,
            far: vec![0; n_el],
            saved: now.clone(),
            now,
            model,
        })
    }
}

pub(super) type SpecError<'a> = &'a dyn Fn(&str, String) -> SceneError;

/// The coated models a scene's build has made, by what each was made from: a scene of many
/// bodies of one URDF and coating (a pile of bricks) loads and coats it once, the others taking
/// a copy (the same bits: coating is deterministic). Only within one build (or the builds a
/// caller shares it between, [`World::new_sharing`]), so that a file changed on disk is read
/// again by the next.
pub(crate) type CoatCache = Vec<(String, Model, Vec<String>)>;

/// [`coated_model`], or a copy of the one made from the same inputs earlier in this build,
/// with the same warnings.
fn cached_coated_model(
    b: &BodySpec,
    shared: &BodySettings,
    warnings: &mut Vec<String>,
    cache: &mut CoatCache,
) -> Result<Model, BuildError> {
    // Everything `coated_model` reads; a fixed base is placed before it is coated, so its pose
    // too (exact: f64's Debug form round-trips).
    let key = format!(
        "{:?}|{:?}|{}|{:?}|{}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}",
        b.urdf,
        b.urdf_text,
        b.floating,
        b.package_path,
        b.strict,
        b.coating,
        b.coating_settings,
        b.srdf,
        b.srdf_text,
        b.self_collision,
        shared.gravity,
        (!b.floating).then_some((b.position, b.rpy)),
    );
    if let Some((_, model, said)) = cache.iter().find(|(k, ..)| *k == key) {
        warnings.extend(said.iter().cloned());
        return Ok(model.clone());
    }
    let mut said = Vec::new();
    let model = coated_model(b, shared, &mut said)?;
    warnings.extend(said.iter().cloned());
    cache.push((key, model.clone(), said));
    Ok(model)
}

/// The body's URDF loaded (from its file or its text), its root placed, every link coated.
fn coated_model(
    b: &BodySpec,
    shared: &BodySettings,
    warnings: &mut Vec<String>,
) -> Result<Model, BuildError> {
    let opts = LoadOptions {
        base: if b.floating {
            BaseMode::Floating
        } else {
            BaseMode::Auto
        },
        package_paths: PackagePaths::new(&b.package_path),
        strict: b.strict,
    };
    let loaded = match &b.urdf_text {
        Some(text) => crate::model::load_urdf_str(text, &b.urdf, &opts)?,
        None => load_urdf(&b.urdf, &opts)?,
    };
    warnings.extend(loaded.warnings);
    let mut model = loaded.model;
    model.gravity = shared.gravity;
    let pose = Pose::from_xyz_rpy(b.position, b.rpy);
    if !model.floating_base() {
        model.place_root(&pose);
    }
    let file = match (&b.coating_settings, &b.coating) {
        (Some(c), _) => {
            c.validate()?;
            Some(c.clone())
        }
        (None, Some(p)) => Some(CoatingFile::read(p)?),
        (None, None) => None,
    };
    if let Some(srdf) = &b.srdf {
        let name = srdf.display().to_string();
        let pairs = match &b.srdf_text {
            Some(text) => crate::model::parse_srdf(text, &name)?,
            None => crate::model::read_srdf(srdf)?,
        };
        model.disable_collisions(&pairs, &name)?;
    }
    let coated = coat(&model, file.as_ref(), b.self_collision)?;
    warnings.extend(coated.warnings);
    model.flesh = coated.flesh;
    Ok(model)
}

/// The initial state (a floating base at the body's pose; `q0`, `v0` by name) and the
/// constant torques.
fn initial_state(
    b: &BodySpec,
    model: &Model,
    serr: SpecError,
) -> Result<(State, Inputs), SceneError> {
    let mut state = State::new(model);
    if model.floating_base() {
        let q = nalgebra::UnitQuaternion::from_euler_angles(b.rpy[0], b.rpy[1], b.rpy[2]);
        let c = q.into_inner();
        for (k, x) in [
            b.position[0],
            b.position[1],
            b.position[2],
            c.i,
            c.j,
            c.k,
            c.w,
        ]
        .iter()
        .enumerate()
        {
            state.q[k] = *x;
        }
    }
    let (qn, vn) = (model.q_names(), model.v_names());
    let mut inputs = Inputs::new(model);
    let set = |key: &str,
               values: &BTreeMap<String, f64>,
               names: &[String],
               target: &mut nalgebra::DVector<f64>| {
        for (n, x) in values {
            let k = names.iter().position(|m| m == n).ok_or_else(|| {
                serr(
                    key,
                    format!("unknown name '{n}'; valid: {}", names.join(", ")),
                )
            })?;
            target[k] = *x;
        }
        Ok::<(), SceneError>(())
    };
    set("q0", &b.q0, &qn, &mut state.q)?;
    set("v0", &b.v0, &vn, &mut state.v)?;
    set("torque", &b.torque, &vn, &mut inputs.tau)?;
    Ok((state, inputs))
}

/// The body's external forces over time intervals, on links named in its URDF.
fn timed_forces(
    b: &BodySpec,
    model: &Model,
    serr: SpecError,
) -> Result<Vec<TimedForce>, SceneError> {
    let mut forces = Vec::new();
    for (k, f) in b.forces.iter().enumerate() {
        let frame = model
            .frames
            .iter()
            .position(|fr| fr.name == f.link)
            .ok_or_else(|| {
                serr(
                    &format!("force[{k}].link"),
                    format!("no link '{}' in {}", f.link, b.urdf.display()),
                )
            })?;
        forces.push(TimedForce {
            frame,
            force: Vec3::from(f.force),
            torque: Vec3::from(f.torque),
            point: Vec3::from(f.point),
            start: f.start,
            end: f.end,
            at_start: None,
            at_step_start: None,
        });
    }
    Ok(forces)
}

impl BodyShape {
    /// The contact geometry of every element, and each rigid body's inverse inertia;
    /// `Err((link, why))` for an envelope that is not a valid mesh.
    fn of(model: &Model) -> Result<BodyShape, (String, String)> {
        let els = &model.flesh.elements;
        let local_box: Vec<Aabb> = els
            .iter()
            .map(|e| {
                let mut pts: Vec<Vec3> = (0..e.cylinders())
                    .map(|i| e.point(i, 1.25 * e.rest[i]))
                    .collect();
                pts.extend_from_slice(&e.ends);
                pts.push(e.anchor);
                Aabb::of_points(&pts)
            })
            .collect();
        // The rest envelope's vertices, once: its BVH, its box and the narrow phase read them.
        let rest_vertices: Vec<Vec<Vec3>> = els
            .iter()
            .map(|e| {
                (0..e.cylinders() as u32 + 2)
                    .map(|v| e.rest_vertex(v))
                    .collect()
            })
            .collect();
        Ok(BodyShape {
            inv_inertia: model
                .bodies
                .iter()
                .map(|b| b.inertia.inertia_com.try_inverse())
                .collect(),
            envelope: els.iter().map(|e| e.envelope_triangles()).collect(),
            rest_envelope: els
                .iter()
                .zip(&rest_vertices)
                .map(|(e, v)| {
                    Envelope::new(v, &e.envelope_triangles())
                        .map_err(|m| (e.link.clone(), m.to_string()))
                })
                .collect::<Result<Vec<_>, _>>()?,
            rest_springs: els
                .iter()
                .map(|e| {
                    SegmentTree::new((0..e.cylinders()).map(|i| (e.anchor, e.point(i, e.rest[i]))))
                })
                .collect(),
            rest_box: rest_vertices.iter().map(|v| Aabb::of_points(v)).collect(),
            rest_vertices,
            reach: local_box
                .iter()
                .map(|b| b.min.abs().sup(&b.max.abs()).norm())
                .collect(),
            shortest: els
                .iter()
                .map(|e| e.rest.iter().copied().fold(f64::INFINITY, f64::min))
                .collect(),
            local_box,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn repo(p: &str) -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(p)
    }

    /// Two blocks of blocks_collide.scene.toml, made in memory.
    fn block(name: &str, x: f64, vx: f64) -> BodySpec {
        BodySpec {
            floating: true,
            position: [x, if vx < 0.0 { 0.03 } else { 0.0 }, 0.0],
            v0: [("base_vx".to_string(), vx)].into(),
            ..BodySpec::new(name, repo("urdf/block.urdf"))
        }
    }

    fn scene(bodies: Vec<BodySpec>) -> SceneFile {
        SceneFile {
            dt: 0.0005,
            gravity: [0.0; 3],
            bodies,
            ..SceneFile::default()
        }
    }

    fn run(w: &mut World, steps: usize) -> Vec<f64> {
        for _ in 0..steps {
            w.step().unwrap();
        }
        w.bodies
            .iter()
            .flat_map(|b| b.now.state.q.iter().chain(b.now.state.v.iter()).copied())
            .collect()
    }

    #[test]
    fn a_scene_made_in_memory_steps_as_its_file_does() {
        let text = "dt = 0.0005\ngravity = [0, 0, 0]\n\
            [[body]]\nname = \"left\"\nurdf = \"block.urdf\"\nfloating = true\n\
            position = [-0.25, 0, 0]\nv0 = { base_vx = 1.0 }\n\
            [[body]]\nname = \"right\"\nurdf = \"block.urdf\"\nfloating = true\n\
            position = [0.25, 0.03, 0]\nv0 = { base_vx = -1.0 }\n";
        let parsed = SceneFile::parse(text, &repo("urdf")).unwrap();
        let built = scene(vec![block("left", -0.25, 1.0), block("right", 0.25, -1.0)]);
        let (mut a, mut b) = (World::new(&parsed).unwrap(), World::new(&built).unwrap());
        let (qa, qb) = (run(&mut a, 600), run(&mut b, 600));
        assert!(a.stats.max_flesh_contacts > 0, "the blocks must collide");
        assert_eq!(qa, qb);
    }

    #[test]
    fn a_body_spawned_before_the_first_step_is_one_that_was_there() {
        let both = scene(vec![block("left", -0.25, 1.0), block("right", 0.25, -1.0)]);
        let mut a = World::new(&both).unwrap();
        let mut b = World::new(&scene(vec![block("left", -0.25, 1.0)])).unwrap();
        let (i, warnings) = b.add_body(&block("right", 0.25, -1.0)).unwrap();
        assert_eq!((i, warnings.len()), (1, 0));
        assert_eq!(b.leaves.len(), a.leaves.len());
        assert_eq!(run(&mut a, 600), run(&mut b, 600));
        assert!(b.stats.max_flesh_contacts > 0);
        // A name in use, a missing URDF: errors naming the body, the world unchanged.
        let e = b
            .add_body(&block("right", 0.0, 1.0))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("spawned body 'right'") && e.contains("has this name"),
            "{e}"
        );
        let e = b
            .add_body(&BodySpec::new("ghost", "/nonexistent.urdf"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("no such file: /nonexistent.urdf"), "{e}");
        assert_eq!(b.bodies.len(), 2);
    }

    #[test]
    fn a_removed_body_takes_its_contacts_and_leaves_with_it() {
        let both = scene(vec![block("left", -0.25, 1.0), block("right", 0.25, -1.0)]);
        let mut w = World::new(&both).unwrap();
        let per_body = w.leaves.len() / 2;
        while w.flesh_contacts.is_empty() {
            w.step().unwrap();
        }
        assert!(!w.remove_body("nobody"));
        assert!(w.remove_body("left"));
        assert_eq!(w.bodies.len(), 1);
        assert_eq!(w.bodies[0].name, "right");
        assert_eq!(w.leaves.len(), per_body);
        assert!(w.flesh_contacts.is_empty() && w.contacts.is_empty());
        // The one left flies on freely: its momentum stays.
        let before = w.totals();
        run(&mut w, 100);
        let after = w.totals();
        assert!((after.linear - before.linear).norm() < 1e-12 * before.linear.norm());
    }
}
