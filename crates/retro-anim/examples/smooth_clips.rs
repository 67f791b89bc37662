//! Smoothed variants of the motion clips, for measuring the encoder on clips with less noise:
//! `cargo run --release -p retro-anim --example smooth_clips -- <passes> <folder>` writes each
//! clip of `tests-data/motion/`, with every key but the first and last replaced `passes` times
//! by the (1/4, 1/2, 1/4) blend of it and its neighbours (rotations renormalised, each in the
//! key's hemisphere), as `<folder>/<clip>s<passes>.json`. `encoder_table` and `encoder_bound`
//! then take that folder as their argument.

#[path = "../benches/common/motion.rs"]
mod motion;

fn smooth<const N: usize>(keys: &mut [[f32; N]], rotation: bool) {
    let old = keys.to_vec();
    for (i, key) in keys.iter_mut().enumerate().take(old.len() - 1).skip(1) {
        let (p, c, n) = (old[i - 1], old[i], old[i + 1]);
        let side = |o: [f32; N]| {
            let dot: f32 = o.iter().zip(&c).map(|(a, b)| a * b).sum();
            if rotation && dot < 0.0 {
                -1.0
            } else {
                1.0
            }
        };
        let (sp, sn) = (side(p), side(n));
        let mut out: [f32; N] =
            core::array::from_fn(|j| 0.25 * sp * p[j] + 0.5 * c[j] + 0.25 * sn * n[j]);
        if rotation {
            let len = out.iter().map(|v| v * v).sum::<f32>().sqrt();
            out.iter_mut().for_each(|v| *v /= len);
        }
        *key = out;
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let (Some(passes), Some(folder)) = (args.next(), args.next()) else {
        eprintln!("usage: smooth_clips <passes> <folder>");
        std::process::exit(2);
    };
    let passes: u32 = passes.parse().expect("passes is a number");
    std::fs::create_dir_all(&folder).expect("create the folder");
    for name in motion::clip_names() {
        let mut a = motion::clip(&name);
        for c in &mut a.channels {
            for _ in 0..passes {
                if c.rotations.len() > 2 {
                    smooth(&mut c.rotations, true);
                }
                if let Some(t) = c.translations.as_mut().filter(|t| t.len() > 2) {
                    smooth(t, false);
                }
            }
        }
        let path = std::path::Path::new(&folder).join(format!("{name}s{passes}.json"));
        std::fs::write(&path, a.to_json(false)).expect("write the clip");
        println!("{}", path.display());
    }
}
