//! Building a world: every body loaded, placed and coated, with its fixed contact geometry
//! (envelopes, spring trees, boxes); obstacles from the scene.

use super::*;

impl World {
    /// Build a world from a scene file: load, place and coat every body, build obstacles.
    pub fn from_scene(path: &Path) -> Result<World, anyhow::Error> {
        let scene = SceneFile::read(path)?;
        let mut warnings = Vec::new();
        let mut bodies = Vec::new();
        for (i, b) in scene.bodies.iter().enumerate() {
            let key = |k: &str| format!("body[{i}] ('{}').{k}", b.name);
            let serr = |k: &str, msg: String| SceneError {
                file: path.display().to_string(),
                key: key(k),
                msg,
            };
            let opts = LoadOptions {
                base: if b.floating {
                    BaseMode::Floating
                } else {
                    BaseMode::Auto
                },
                package_paths: PackagePaths::new(&b.package_path),
            };
            let loaded = load_urdf(&b.urdf, &opts)?;
            warnings.extend(loaded.warnings);
            let mut model = loaded.model;
            model.gravity = Vec3::from(scene.gravity);
            let pose = Pose::from_xyz_rpy(b.position, b.rpy);
            if !model.floating_base() {
                model.place_root(&pose);
            }
            let file = b.coating.as_deref().map(CoatingFile::read).transpose()?;
            let coated = coat(&model, file.as_ref())?;
            warnings.extend(coated.warnings);
            model.flesh = coated.flesh;
            let mut state = State::new(&model);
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
            let mut inputs = Inputs::new(&model);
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
            // Held joints: 1-DOF joints only (a floating base is not held).
            let joint_names: Vec<String> = model
                .bodies
                .iter()
                .map(|j| {
                    if j.nv() == 1 {
                        j.joint.clone()
                    } else {
                        String::new()
                    }
                })
                .collect();
            let mut hold_kp = nalgebra::DVector::zeros(model.nv);
            let mut hold_kd = nalgebra::DVector::zeros(model.nv);
            for (key, map, gains) in [
                ("hold_stiffness", &b.hold_stiffness, &mut hold_kp),
                ("hold_damping", &b.hold_damping, &mut hold_kd),
            ] {
                for (n, x) in map {
                    let j = joint_names
                        .iter()
                        .position(|m| !m.is_empty() && m == n)
                        .ok_or_else(|| {
                            serr(
                                key,
                                format!(
                                    "no 1-DOF joint '{n}'; valid: {}",
                                    joint_names
                                        .iter()
                                        .filter(|m| !m.is_empty())
                                        .cloned()
                                        .collect::<Vec<_>>()
                                        .join(", ")
                                ),
                            )
                        })?;
                    gains[model.bodies[j].idx_v] = *x;
                }
            }
            // No hold: empty gains (the stepper then skips it).
            let held = !(b.hold_stiffness.is_empty() && b.hold_damping.is_empty());
            let control = JointControl {
                gravity_compensation: b.gravity_compensation,
                kp: if held { hold_kp } else { Default::default() },
                kd: if held { hold_kd } else { Default::default() },
                q_ref: if held {
                    state.q.clone()
                } else {
                    Default::default()
                },
            };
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
            inputs.f_ext = vec![Force::ZERO; model.bodies.len()];
            inputs.f_ext_world = vec![Force::ZERO; model.bodies.len()];
            let n = model.flesh.cylinders;
            let rest_envelope = model
                .flesh
                .elements
                .iter()
                .map(|e| {
                    e.rest_envelope().map_err(|m| SceneError {
                        file: path.display().to_string(),
                        key: format!("body[{i}] ('{}')", b.name),
                        msg: format!(
                            "link '{}': its flesh envelope is not a valid mesh: {m}",
                            e.link
                        ),
                    })
                })
                .collect::<Result<Vec<_>, _>>()?;
            let local_box: Vec<Aabb> = model
                .flesh
                .elements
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
            let saved = Saved {
                state: state.clone(),
                prev_len: state.flesh.length.clone(),
                inputs: inputs.clone(),
                energy: BodyEnergy::default(),
                in_contact: false,
                awake: vec![true; model.flesh.elements.len()],
                touched: vec![false; model.flesh.elements.len()],
                locked: vec![false; state.flesh.length.len()],
            };
            bodies.push(Body {
                name: b.name.clone(),
                torque: inputs.tau.clone(),
                applied: inputs.tau.clone(),
                self_collision: b.self_collision,
                friction: b.friction,
                joint_limits: b.joint_limits,
                forces,
                energy: BodyEnergy::default(),
                in_contact: false,
                stepper: Stepper::with_control(
                    &model,
                    scene.integrator.parse::<Integrator>().unwrap_or_default(),
                    control,
                ),
                free: FreeUpdate::with_method(
                    &model.flesh,
                    scene.flesh_integrator.parse().unwrap_or_default(),
                ),
                aux: Scratch::new(&model),
                impulses: Impulses::new(&model),
                locked: vec![false; n],
                envelope: model
                    .flesh
                    .elements
                    .iter()
                    .map(|e| e.envelope_triangles())
                    .collect(),
                rest_envelope,
                rest_springs: model
                    .flesh
                    .elements
                    .iter()
                    .map(|e| {
                        SegmentTree::new(
                            (0..e.cylinders()).map(|i| (e.anchor, e.point(i, e.rest[i]))),
                        )
                    })
                    .collect(),
                rest_box: model
                    .flesh
                    .elements
                    .iter()
                    .map(|e| {
                        Aabb::of_points(
                            &(0..e.cylinders() as u32 + 2)
                                .map(|v| e.rest_vertex(v))
                                .collect::<Vec<_>>(),
                        )
                    })
                    .collect(),
                prev_len: state.flesh.length.clone(),
                reach: local_box
                    .iter()
                    .map(|b| b.min.abs().sup(&b.max.abs()).norm())
                    .collect(),
                shortest: model
                    .flesh
                    .elements
                    .iter()
                    .map(|e| e.rest.iter().copied().fold(f64::INFINITY, f64::min))
                    .collect(),
                start_pose: vec![Pose::IDENTITY; model.flesh.elements.len()],
                awake: model
                    .flesh
                    .elements
                    .iter()
                    .map(|e| !matches!(e.variant, Variant::Fine(_)))
                    .collect(),
                touched: vec![false; model.flesh.elements.len()],
                resting: vec![false; model.flesh.elements.len()],
                active: model
                    .flesh
                    .elements
                    .iter()
                    .map(|e| !matches!(e.variant, Variant::Fine(_)))
                    .collect(),
                far: vec![0; model.flesh.elements.len()],
                local_box,
                work: vec![
                    0.0;
                    model
                        .flesh
                        .elements
                        .iter()
                        .map(|e| e.cylinders())
                        .max()
                        .unwrap_or(0)
                ],
                saved,
                model,
                state,
                inputs,
            });
        }
        let mut obstacles = Vec::new();
        let mut paths = Vec::new();
        for (i, o) in scene.obstacles.iter().enumerate() {
            let shape = scene.obstacle_shape(i, path)?;
            let pose = Pose::from_xyz_rpy(o.position, o.rpy);
            obstacles.push(Obstacle::new(&shape, &pose).map_err(|e| SceneError {
                file: path.display().to_string(),
                key: format!("obstacle[{i}] ('{}')", o.name),
                msg: e,
            })?);
            paths.push(ObstaclePath {
                velocity: Vec3::from(o.velocity),
                amplitude: Vec3::from(o.amplitude),
                frequency: o.frequency,
                ..ObstaclePath::fixed(pose, o.friction)
            });
        }
        let mut leaves: Vec<(usize, usize)> = Vec::new();
        let mut welded = Vec::new();
        for (bi, b) in bodies.iter().enumerate() {
            for (ei, e) in b.model.flesh.elements.iter().enumerate() {
                // Only elements that can touch something: not those the coating file says
                // never collide.
                if e.collides {
                    leaves.push((bi, ei));
                    welded.push(b.model.frames[e.frame].body.is_none());
                }
            }
        }
        let bounded: Vec<usize> = (0..obstacles.len())
            .filter(|&k| obstacles[k].aabb.is_some())
            .collect();
        let n_leaves = leaves.len() + bounded.len();
        let dt_min = scene.dt_min.unwrap_or(scene.dt / 1024.0);
        let springs: usize = bodies.iter().map(|b| b.model.flesh.cylinders).sum();
        let mut world = World {
            bodies,
            obstacle_names: scene.obstacles.iter().map(|o| o.name.clone()).collect(),
            obstacles,
            paths,
            dt: scene.dt,
            dt_min,
            dt_now: scene.dt,
            adaptive: scene.adaptive,
            lod: scene.level_of_detail,
            energy_tolerance: scene.energy_tolerance,
            kernel: scene.kernel,
            restitution: scene.restitution,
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
            leaves,
            welded,
            boxes: vec![
                Aabb {
                    min: Vec3::zeros(),
                    max: Vec3::zeros()
                };
                n_leaves
            ],
            candidates: Vec::with_capacity(springs),
            bounded,
            obstacle_power: 0.0,
            saved_t: 0.0,
            saved_obstacle_power: 0.0,
            saved_contacts: Vec::with_capacity(springs),
            saved_flesh_contacts: Vec::with_capacity(springs),
            calm: 0,
        };
        if !world.lod {
            world.set_level_of_detail(false);
        }
        // The contacts, forces and energy of the initial state.
        world.detect(0.0);
        world.stats.max_contacts = 0;
        world.stats.max_flesh_contacts = 0;
        world.stats.max_penetration = 0.0;
        Ok(world)
    }
}
