//! What a viewer draws: every body's frame on `/tf` and its geometry on `/scene`, frame-
//! locked to the body frames and sent once; the ground on `/road`.
//!
//! Shoes, wheels, the sprocket's teeth and the pins come from the contact model's exact
//! geometry; a body without contact geometry (hull, arms, a rig's shoes) is drawn as the
//! box of its mass and principal inertia.

use super::mcap_log::timestamp;
use crate::engine::contact::dispatch::{ContactModel, WheelKind};
use crate::engine::{BodyId, Mechanism, Pose, Quat, State, Vec3};
use foxglove::messages::{
    Color, CubePrimitive, CylinderPrimitive, FrameTransform, FrameTransforms, Point3,
    Pose as FgPose, Quaternion, SceneEntity, SceneUpdate, TriangleListPrimitive, Vector3,
};

/// The world frame's name on `/tf`.
pub const WORLD: &str = "world";

fn vector(v: &Vec3) -> Vector3 {
    Vector3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

fn quaternion(q: &Quat) -> Quaternion {
    Quaternion {
        x: q.i,
        y: q.j,
        z: q.k,
        w: q.w,
    }
}

fn fg_pose(p: &Pose) -> FgPose {
    FgPose {
        position: Some(vector(&p.translation.vector)),
        orientation: Some(quaternion(&p.rotation)),
    }
}

fn color(r: f64, g: f64, b: f64) -> Color {
    Color { r, g, b, a: 1.0 }
}

/// The world → body transforms at `state`.
pub fn frame_transforms(mech: &Mechanism, state: &State) -> FrameTransforms {
    FrameTransforms {
        transforms: mech
            .bodies
            .iter()
            .zip(&state.bodies)
            .map(|(b, s)| FrameTransform {
                timestamp: Some(timestamp(state.t_s)),
                parent_frame_id: WORLD.into(),
                child_frame_id: b.name.clone(),
                translation: Some(vector(&s.position_m)),
                rotation: Some(quaternion(&s.orientation)),
            })
            .collect(),
    }
}

/// Edge lengths of the uniform box with the body's mass and principal inertia:
/// `a² = 6 (I_y + I_z − I_x)/m`, and so on.
fn inertia_box(mass_kg: f64, inertia: &Vec3) -> Vec3 {
    let edge = |i: f64, j: f64, k: f64| (6.0 * (j + k - i) / mass_kg).max(1e-4).sqrt();
    Vec3::new(
        edge(inertia.x, inertia.y, inertia.z),
        edge(inertia.y, inertia.z, inertia.x),
        edge(inertia.z, inertia.x, inertia.y),
    )
}

/// A cylinder of axis body y (Foxglove's cylinders stand on their local z).
fn lateral_cylinder(centre: Vec3, radius_m: f64, width_m: f64, c: Color) -> CylinderPrimitive {
    let pose = Pose::from_parts(
        centre.into(),
        Quat::from_axis_angle(&Vec3::x_axis(), std::f64::consts::FRAC_PI_2),
    );
    CylinderPrimitive {
        pose: Some(fg_pose(&pose)),
        size: Some(Vector3 {
            x: 2.0 * radius_m,
            y: 2.0 * radius_m,
            z: width_m,
        }),
        bottom_scale: 1.0,
        top_scale: 1.0,
        color: Some(c),
    }
}

fn cube(centre: Vec3, size: Vec3, c: Color) -> CubePrimitive {
    CubePrimitive {
        pose: Some(fg_pose(&Pose::translation(centre.x, centre.y, centre.z))),
        size: Some(vector(&size)),
        color: Some(c),
    }
}

fn entity(t_s: f64, mech: &Mechanism, body: BodyId) -> SceneEntity {
    SceneEntity {
        timestamp: Some(timestamp(t_s)),
        frame_id: mech.bodies[body.0].name.clone(),
        id: mech.bodies[body.0].name.clone(),
        frame_locked: true,
        ..Default::default()
    }
}

/// The geometry of every body, frame-locked to its frame.
pub fn scene(mech: &Mechanism, t_s: f64) -> SceneUpdate {
    let mut entities: Vec<SceneEntity> = (0..mech.n_bodies())
        .map(|i| entity(t_s, mech, BodyId(i)))
        .collect();
    let steel = color(0.35, 0.37, 0.40);
    let rubber = color(0.12, 0.12, 0.12);
    let mut drawn = vec![false; mech.n_bodies()];
    if let Some(contact) = &mech.contact {
        add_contact_geometry(contact, &mut entities, &mut drawn, steel, rubber);
    }
    for (i, b) in mech.bodies.iter().enumerate().filter(|(i, _)| !drawn[*i]) {
        let hull_green = color(0.36, 0.42, 0.27);
        entities[i].cubes.push(cube(
            Vec3::zeros(),
            inertia_box(b.mass_kg, &b.inertia_kg_m2),
            hull_green,
        ));
    }
    SceneUpdate {
        deletions: Vec::new(),
        entities,
    }
}

fn add_contact_geometry(
    contact: &ContactModel,
    entities: &mut [SceneEntity],
    drawn: &mut [bool],
    steel: Color,
    rubber: Color,
) {
    for shoe in &contact.shoes {
        let e = &mut entities[shoe.body.0];
        let [a, b] = shoe.wheel_face_m;
        let ground = shoe.ground_points_m.first().map_or(a.z, |p| p.z);
        let (inner, outer) = (a.z.min(ground), a.z.max(ground));
        let size = Vec3::new((b - a).norm(), shoe.width_m, outer - inner);
        e.cubes.push(cube(
            Vec3::new(0.5 * (a.x + b.x), 0.0, 0.5 * (inner + outer)),
            size,
            rubber,
        ));
        e.cylinders.push(lateral_cylinder(
            shoe.pin_m,
            shoe.pin_radius_m,
            1.1 * shoe.width_m,
            steel,
        ));
        drawn[shoe.body.0] = true;
    }
    for wheel in &contact.wheels {
        let e = &mut entities[wheel.body.0];
        let c = match wheel.kind {
            WheelKind::Sprocket => steel,
            _ => color(0.25, 0.27, 0.22),
        };
        e.cylinders.push(lateral_cylinder(
            Vec3::zeros(),
            wheel.radius_m,
            wheel.width_m,
            c,
        ));
        if let Some(t) = &wheel.teeth {
            for j in 0..t.count {
                let angle =
                    t.seat_phase_rad + (j as f64 + 0.5) * std::f64::consts::TAU / t.count as f64;
                let centre = t.pitch_radius_m * Vec3::new(angle.cos(), 0.0, angle.sin());
                e.cylinders.push(lateral_cylinder(
                    centre,
                    t.tooth_radius_m,
                    0.5 * wheel.width_m,
                    steel,
                ));
            }
        }
        drawn[wheel.body.0] = true;
    }
}

/// `/road`'s one entity, in the world frame.
fn road_update(t_s: f64, entity: SceneEntity) -> SceneUpdate {
    SceneUpdate {
        deletions: Vec::new(),
        entities: vec![SceneEntity {
            timestamp: Some(timestamp(t_s)),
            frame_id: WORLD.into(),
            id: "road".into(),
            frame_locked: true,
            ..entity
        }],
    }
}

/// The flat ground under the vehicle's path: a 200 m × 8 m slab centred on `centre`.
pub fn flat_road(height_m: f64, centre: &Vec3, t_s: f64) -> SceneUpdate {
    let slab = 0.05;
    let cubes = vec![cube(
        Vec3::new(centre.x, centre.y, height_m - 0.5 * slab),
        Vec3::new(200.0, 8.0, slab),
        color(0.55, 0.55, 0.5),
    )];
    road_update(
        t_s,
        SceneEntity {
            cubes,
            ..Default::default()
        },
    )
}

/// A road surface as a triangle mesh: `rows` lines across the road (y from −`half_width_m`
/// to +`half_width_m`, `across` points each) at the x positions `xs`, heights from
/// `height(x, y)`; one entity in the world frame.
pub fn road_mesh(
    xs: &[f64],
    half_width_m: f64,
    across: usize,
    height: &dyn Fn(f64, f64) -> f64,
    t_s: f64,
) -> SceneUpdate {
    let across = across.max(2);
    let ys: Vec<f64> = (0..across)
        .map(|j| -half_width_m + 2.0 * half_width_m * j as f64 / (across - 1) as f64)
        .collect();
    let points: Vec<Point3> = xs
        .iter()
        .flat_map(|&x| ys.iter().map(move |&y| (x, y)))
        .map(|(x, y)| Point3 {
            x,
            y,
            z: height(x, y),
        })
        .collect();
    let mut indices = Vec::new();
    let at = |i: usize, j: usize| (i * across + j) as u32;
    for i in 1..xs.len() {
        for j in 1..across {
            let (a, b, c, d) = (at(i - 1, j - 1), at(i, j - 1), at(i, j), at(i - 1, j));
            indices.extend_from_slice(&[a, b, c, a, c, d]);
        }
    }
    let triangles = vec![TriangleListPrimitive {
        pose: Some(fg_pose(&Pose::identity())),
        points,
        color: Some(color(0.55, 0.55, 0.5)),
        colors: Vec::new(),
        indices,
    }];
    road_update(
        t_s,
        SceneEntity {
            triangles,
            ..Default::default()
        },
    )
}

#[cfg(test)]
mod tests {
    use super::inertia_box;
    use crate::engine::Vec3;

    /// A 2 × 1 × 0.5 m box of 12 kg has I = m/12·(b² + c²), ...; the edges come back.
    #[test]
    fn inertia_box_inverts_the_box_inertia() {
        let (m, a, b, c) = (12.0, 2.0, 1.0, 0.5);
        let i = Vec3::new(
            m / 12.0 * (b * b + c * c),
            m / 12.0 * (a * a + c * c),
            m / 12.0 * (a * a + b * b),
        );
        assert!((inertia_box(m, &i) - Vec3::new(a, b, c)).norm() < 1e-12);
    }
}
