//! The example signs on the default signer, sampled at 30 frames a second: no hand or
//! finger goes more than 5 mm into the body or into the other hand, except where the sign
//! is written to touch; and where it touches, the touching part is within 1 cm of the
//! place it touches.
//!
//! The body is the default avatar's own shape description (the generator's capsules and
//! ellipsoids, each carried rigidly by its joint), the hands are its posed skin.

use animator::{compile, CompileOptions, LimitTable};
use avatar::default_avatar::default_avatar;
use gebaar_avatargen::body::{Body, PartId};
use hanim::{Affine3A, Vec3};
use notation::signstep::SignStep;
use notation::NotationParser;

/// Where a sign is written to touch, in a time window.
struct Contact {
    from: f32,
    to: f32,
    /// The site that touches (on the right hand unless it says `l_`).
    site: &'static str,
    /// What it touches: the body, or the other hand.
    on: Target,
}

#[derive(Clone, Copy, PartialEq)]
enum Target {
    Body,
    OtherHand,
}

fn contacts(sign: &str) -> Vec<Contact> {
    match sign {
        // Fingertips on the chin.
        "thank-you" => vec![Contact {
            from: 0.9,
            to: 1.2,
            site: "r_carpal_distal_phalanx_3",
            on: Target::Body,
        }],
        // Fingertips on the forehead (KNOW).
        "dont-know" => vec![Contact {
            from: 0.95,
            to: 1.15,
            site: "r_carpal_distal_phalanx_3",
            on: Target::Body,
        }],
        // The fingertips meet like a roof, twice.
        "home" => vec![
            Contact {
                from: 0.75,
                to: 0.85,
                site: "r_carpal_distal_phalanx_3",
                on: Target::OtherHand,
            },
            Contact {
                from: 1.55,
                to: 1.65,
                site: "r_carpal_distal_phalanx_3",
                on: Target::OtherHand,
            },
        ],
        _ => Vec::new(),
    }
}

struct Posed {
    /// World transforms of the joints.
    world: Vec<Affine3A>,
    /// Per primitive: world to rest-pose transform, and its bounding sphere in the world.
    inv: Vec<Affine3A>,
    spheres: Vec<(Vec3, f32)>,
}

impl Posed {
    fn new(body: &Body, world: Vec<Affine3A>) -> Posed {
        let c = body.skeleton.centres();
        let mut inv = Vec::new();
        let mut spheres = Vec::new();
        for (i, prim) in body.prims.iter().enumerate() {
            let w = world[prim.joint];
            // The arms' shapes are modelled turned out from the trunk.
            let model = body.model_from_neutral(i);
            let (lo, hi) = prim.shape.bounds();
            let mid = model.inverse().transform_point3((lo + hi) * 0.5);
            spheres.push((
                w.transform_point3(mid - c[prim.joint]),
                (hi - lo).length() * 0.5,
            ));
            inv.push(model * Affine3A::from_translation(c[prim.joint]) * w.inverse());
        }
        Posed {
            world,
            inv,
            spheres,
        }
    }
}

/// Signed distance from `p` to the primitives of `body` that `take` accepts, each carried
/// by its joint's world transform.
fn distance(
    body: &Body,
    parts: &[PartId],
    posed: &Posed,
    p: Vec3,
    take: impl Fn(PartId) -> bool,
) -> f32 {
    let mut d = f32::INFINITY;
    for (i, prim) in body.prims.iter().enumerate() {
        let (c, r) = posed.spheres[i];
        if (p - c).length() - r > d.min(0.05) || !take(parts[i]) {
            continue;
        }
        d = d.min(prim.shape.distance(posed.inv[i].transform_point3(p)));
    }
    d
}

fn check(sign: &str) {
    let a = default_avatar();
    let body = Body::new();
    let parts = body.part_of();
    let path = format!(
        "{}/../../examples/signs/{sign}.signstep.xml",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap();
    let score = SignStep.parse(&path, &text).unwrap();
    let limits = LimitTable::anatomical();
    let tl = compile(
        &score,
        &a.skeleton,
        &CompileOptions {
            limits: Some(&limits),
            action: None,
            body: None,
        },
    )
    .unwrap();
    assert!(tl.warnings().is_empty(), "{sign}: {:?}", tl.warnings());
    let s = &a.skeleton;
    // Which side's hand each joint belongs to.
    let hand_root = [
        s.find("l_radiocarpal").unwrap(),
        s.find("r_radiocarpal").unwrap(),
    ];
    let side_of = |mut j: usize| -> Option<usize> {
        loop {
            if let Some(k) = hand_root.iter().position(|&h| h == j) {
                return Some(k);
            }
            j = s.parent(j)?;
        }
    };
    let joint_side: Vec<Option<usize>> = (0..s.len()).map(side_of).collect();
    let contacts = contacts(sign);
    let mut met = vec![f32::INFINITY; contacts.len()];
    let mut worst = (0.0f32, 0.0f32, String::new());
    let mut pose = s.neutral_pose();
    let mut rp = render::Posed::default();
    let frames = (tl.duration() * 30.0).ceil() as usize;
    for f in 0..=frames {
        let t = (f as f64 / 30.0).min(tl.duration());
        pose.reset();
        tl.sample(t, &mut pose);
        let mut world = vec![Affine3A::IDENTITY; s.len()];
        s.world_transforms(&pose, &mut world);
        rp.update(&a, &world);
        let list = rp.draw_list(&a);
        let posed = Posed::new(&body, world);
        let site_at = |name: &str| {
            let site = a.sites.iter().find(|x| x.name == name).unwrap();
            let w = posed.world[site.joint];
            w.transform_point3(site.position - s.centres()[site.joint])
        };
        // Contacts.
        for (k, c) in contacts.iter().enumerate() {
            if t < f64::from(c.from) || t > f64::from(c.to) {
                continue;
            }
            let p = site_at(c.site);
            let side = usize::from(!c.site.starts_with("l_"));
            let other = 1 - side as u8;
            let d = match c.on {
                Target::Body => distance(&body, &parts, &posed, p, |q| {
                    matches!(q, PartId::Core | PartId::Leg(_))
                }),
                Target::OtherHand => distance(
                    &body,
                    &parts,
                    &posed,
                    p,
                    |q| matches!(q, PartId::Palm(x) | PartId::Digit(x, _) if x == other),
                ),
            };
            met[k] = met[k].min(d.abs());
        }
        // Penetration by every hand vertex.
        for (sk, m) in a.skins.iter().zip(&list[a.meshes.len()..]) {
            for (v, inf) in sk.influences.iter().enumerate() {
                let Some(side) = joint_side[inf[0].0 as usize] else {
                    continue;
                };
                let p = m.positions[v];
                let me = side as u8;
                let in_body = -distance(&body, &parts, &posed, p, |q| match q {
                    PartId::Core | PartId::Leg(_) => true,
                    PartId::Arm(x) => x != me,
                    _ => false,
                });
                let in_hand = -distance(
                    &body,
                    &parts,
                    &posed,
                    p,
                    |q| matches!(q, PartId::Palm(x) | PartId::Digit(x, _) if x != me),
                );
                // At a written contact, the touching part may press in (up to 12 mm).
                let touching = contacts.iter().any(|c| {
                    let near = |name: &str| (p - site_at(name)).length() < 0.025;
                    let mirror = c.site.replacen("r_", "l_", 1);
                    t >= f64::from(c.from) - 0.1
                        && t <= f64::from(c.to) + 0.1
                        && match c.on {
                            // Both hands' touching parts.
                            Target::OtherHand => near(c.site) || near(&mirror),
                            Target::Body => {
                                near(c.site) && usize::from(!c.site.starts_with("l_")) == side
                            }
                        }
                });
                let limit = if touching { 0.012 } else { 0.005 };
                for (depth, what) in [(in_body, "the body"), (in_hand, "the other hand")] {
                    if depth - limit > worst.0 - worst.1 {
                        worst = (
                            depth,
                            limit,
                            format!(
                                "t = {t:.2} s: a vertex of the {} hand (at {p:.3}) {:.1} mm into {what}",
                                ["left", "right"][side],
                                depth * 1000.0
                            ),
                        );
                    }
                }
            }
        }
    }
    assert!(worst.0 <= worst.1, "{sign}: {}", worst.2);
    for (k, c) in contacts.iter().enumerate() {
        assert!(
            met[k] <= 0.01,
            "{sign}: {} comes no nearer than {:.1} mm to its contact between {} and {} s",
            c.site,
            met[k] * 1000.0,
            c.from,
            c.to
        );
    }
}

#[test]
fn hello() {
    check("hello");
}
#[test]
fn thank_you() {
    check("thank-you");
}
#[test]
fn yes() {
    check("yes");
}
#[test]
fn no() {
    check("no");
}
#[test]
fn dont_know() {
    check("dont-know");
}
#[test]
fn home() {
    check("home");
}
#[test]
fn weight() {
    check("weight");
}
#[test]
fn maybe() {
    check("maybe");
}

/// For tuning signs: `PROBE=sign:t cargo test -p gebaar --test example_signs_contact probe
/// -- --ignored --nocapture` prints where the hands' sites are against the face's.
#[test]
#[ignore]
fn probe() {
    let Ok(spec) = std::env::var("PROBE") else {
        return;
    };
    let (sign, t) = spec.split_once(':').unwrap();
    let t: f32 = t.parse().unwrap();
    let a = default_avatar();
    let path = format!(
        "{}/../../examples/signs/{sign}.signstep.xml",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap();
    let score = SignStep.parse(&path, &text).unwrap();
    let tl = compile(
        &score,
        &a.skeleton,
        &CompileOptions {
            limits: None,
            action: None,
            body: None,
        },
    )
    .unwrap();
    let s = &a.skeleton;
    let mut pose = s.neutral_pose();
    tl.sample(f64::from(t), &mut pose);
    let mut world = vec![Affine3A::IDENTITY; s.len()];
    s.world_transforms(&pose, &mut world);
    for site in &a.sites {
        let w = world[site.joint];
        let p = w.transform_point3(site.position - s.centres()[site.joint]);
        if site.name.contains("carpal_distal_phalanx")
            || [
                "supramenton",
                "glabella",
                "sellion",
                "menton",
                "skull_vertex",
            ]
            .contains(&site.name.as_str())
        {
            println!("{:32} {:7.3} {:7.3} {:7.3}", site.name, p.x, p.y, p.z);
        }
    }
    for j in ["r_radiocarpal", "r_elbow"] {
        let p = world[s.find(j).unwrap()].transform_point3(hanim::Vec3::ZERO);
        println!("{j:32} {:7.3} {:7.3} {:7.3}", p.x, p.y, p.z);
    }
    let body = Body::new();
    let parts = body.part_of();
    let posed = Posed::new(&body, world);
    for name in ["r_carpal_distal_phalanx_3", "r_carpal_distal_phalanx_1"] {
        let site = a.sites.iter().find(|x| x.name == name).unwrap();
        let p = posed.world[site.joint].transform_point3(site.position - s.centres()[site.joint]);
        let d = distance(&body, &parts, &posed, p, |q| matches!(q, PartId::Core));
        println!("{name} to the body: {:.1} mm", d * 1000.0);
    }
}

/// For tuning THANK YOU's first pose: a small random search for the shoulder, elbow and
/// wrist turns that put the middle fingertip on the chin with the wrist clear of the chest.
#[test]
#[ignore]
fn fit_thank_you() {
    let a = default_avatar();
    let s = &a.skeleton;
    let chin = a
        .sites
        .iter()
        .find(|x| x.name == "supramenton")
        .unwrap()
        .position
        + Vec3::new(0.0, 0.003, 0.006);
    let tip = a
        .sites
        .iter()
        .find(|x| x.name == "r_carpal_distal_phalanx_3")
        .unwrap();
    let j = |n: &str| s.find(n).unwrap();
    let (sh, el, wr) = (j("r_shoulder"), j("r_elbow"), j("r_wrist"));
    let eval = |p: &[f32; 5]| {
        let mut pose = s.neutral_pose();
        pose.rotations[sh] = hanim::Quat::from_axis_angle(Vec3::X, p[1])
            * hanim::Quat::from_axis_angle(Vec3::Y, p[0]);
        pose.rotations[el] = hanim::Quat::from_axis_angle(Vec3::X, p[2]);
        pose.rotations[wr] = hanim::Quat::from_axis_angle(Vec3::Z, p[4])
            * hanim::Quat::from_axis_angle(Vec3::Y, p[3]);
        let mut world = vec![Affine3A::IDENTITY; s.len()];
        s.world_transforms(&pose, &mut world);
        let t = world[tip.joint].transform_point3(tip.position - s.centres()[tip.joint]);
        let w = world[wr].transform_point3(Vec3::ZERO);
        (t - chin).length() + (0.14 - w.z).max(0.0) * 2.0 + (p[4] - 0.8).max(0.0)
    };
    let mut best = ([0.95f32, -0.28, -2.5, -0.6, 0.25], f32::INFINITY);
    best.1 = eval(&best.0);
    let mut seed = 12345u32;
    let mut rnd = || {
        seed ^= seed << 13;
        seed ^= seed >> 17;
        seed ^= seed << 5;
        (seed as f32 / u32::MAX as f32) * 2.0 - 1.0
    };
    for k in 0..20000 {
        let scale = 0.3 * (1.0 - k as f32 / 20000.0) + 0.01;
        let mut p = best.0;
        for v in &mut p {
            *v += rnd() * scale;
        }
        p[2] = p[2].clamp(-2.6, 0.0);
        let e = eval(&p);
        if e < best.1 {
            best = (p, e);
        }
    }
    println!(
        "shoulder y {:.2} x {:.2}, elbow x {:.2}, wrist y {:.2} z {:.2}: {:.1} mm",
        best.0[0],
        best.0[1],
        best.0[2],
        best.0[3],
        best.0[4],
        best.1 * 1000.0
    );
}

/// For tuning YES's S hand: the thumb turns that lay the thumb's tip across the front of
/// the curled index and middle fingers.
#[test]
#[ignore]
fn fit_yes_thumb() {
    let a = default_avatar();
    let s = &a.skeleton;
    let path = format!(
        "{}/../../examples/signs/yes.signstep.xml",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap();
    let score = SignStep.parse(&path, &text).unwrap();
    let opts = CompileOptions {
        limits: None,
        action: None,
        body: None,
    };
    let tl = compile(&score, s, &opts).unwrap();
    let mut base = s.neutral_pose();
    tl.sample(1.0, &mut base);
    let tip = a
        .sites
        .iter()
        .find(|x| x.name == "r_carpal_distal_phalanx_1")
        .unwrap();
    let j = |n: &str| s.find(n).unwrap();
    let (t1, t2, t3) = (j("r_thumb1"), j("r_thumb2"), j("r_thumb3"));
    let eval = |p: &[f32; 4]| {
        let mut pose = base.clone();
        pose.rotations[t1] = hanim::Quat::from_axis_angle(Vec3::X, p[1])
            * hanim::Quat::from_axis_angle(Vec3::Z, p[0]);
        pose.rotations[t2] = hanim::Quat::from_axis_angle(Vec3::Z, p[2]);
        pose.rotations[t3] = hanim::Quat::from_axis_angle(Vec3::Z, p[3]);
        let mut world = vec![Affine3A::IDENTITY; s.len()];
        s.world_transforms(&pose, &mut world);
        let at = |n: &str| world[j(n)].transform_point3(Vec3::ZERO);
        let palm = world[j("r_wrist")].transform_vector3(Vec3::X).normalize();
        let target = (at("r_index3") + at("r_middle3")) * 0.5 + palm * 0.014;
        let t = world[tip.joint].transform_point3(tip.position - s.centres()[tip.joint]);
        (t - target).length() + p.iter().map(|v| (v.abs() - 1.4).max(0.0)).sum::<f32>()
    };
    let mut best = ([0.55f32, 0.45, 0.5, 0.4], f32::INFINITY);
    best.1 = eval(&best.0);
    let mut seed = 777u32;
    let mut rnd = || {
        seed ^= seed << 13;
        seed ^= seed >> 17;
        seed ^= seed << 5;
        (seed as f32 / u32::MAX as f32) * 2.0 - 1.0
    };
    for k in 0..20000 {
        let scale = 0.5 * (1.0 - k as f32 / 20000.0) + 0.01;
        let mut p = best.0;
        for v in &mut p {
            *v += rnd() * scale;
        }
        let e = eval(&p);
        if e < best.1 {
            best = (p, e);
        }
    }
    println!(
        "thumb1 z {:.2} x {:.2}, thumb2 z {:.2}, thumb3 z {:.2}: {:.1} mm",
        best.0[0],
        best.0[1],
        best.0[2],
        best.0[3],
        best.1 * 1000.0
    );
}
