//! Renders the default avatar's eyes close up with the lids open and closed (and a side
//! view of each), for checking the lids by eye: `cargo run --release -p gebaar-render
//! --example face_closeup -- OUT_DIR [LID_ANGLE]` writes `lids-open.png`, `lids-closed.png`,
//! `lids-open-side.png` and `lids-closed-side.png`.

use avatar::default_avatar::{default_avatar, LID_CLOSED};
use hanim::{Affine3A, Quat, Vec3};
use render::{render_frame, Camera, Image, Posed, Raster, Style};

fn main() {
    let mut args = std::env::args().skip(1);
    let dir = std::path::PathBuf::from(args.next().unwrap_or_else(|| ".".into()));
    let angle: f32 = args
        .next()
        .and_then(|a| a.parse().ok())
        .unwrap_or(LID_CLOSED);
    let a = default_avatar();
    let s = &a.skeleton;
    let eye = s.centres()[s.find("l_eyeball_joint").unwrap()];
    let views = [
        (
            "",
            Camera {
                eye: Vec3::new(0.0, eye.y, 0.45),
                target: Vec3::new(0.0, eye.y, 0.0),
                up: Vec3::Y,
                fov_y: 12f32.to_radians(),
            },
        ),
        (
            "-side",
            Camera {
                eye: Vec3::new(eye.x + 0.30, eye.y + 0.02, eye.z + 0.30),
                target: eye,
                up: Vec3::Y,
                fov_y: 10f32.to_radians(),
            },
        ),
    ];
    for (state, lid) in [("open", 0.0), ("closed", angle)] {
        let mut pose = s.neutral_pose();
        for side in ["l", "r"] {
            pose.rotations[s.find(&format!("{side}_eyelid_joint")).unwrap()] =
                Quat::from_rotation_x(lid);
        }
        let mut world = vec![Affine3A::IDENTITY; s.len()];
        s.world_transforms(&pose, &mut world);
        for (suffix, cam) in &views {
            let mut img = Image::new(640, 320);
            render_frame(
                &a,
                &world,
                cam,
                &Style::default(),
                &mut Raster::default(),
                &mut Posed::default(),
                &mut img,
            );
            let path = dir.join(format!("lids-{state}{suffix}.png"));
            render::write::png(&path, &img).expect("write png");
            eprintln!("wrote {}", path.display());
        }
    }
}
