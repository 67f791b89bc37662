//! The encoder's size-versus-error table on the motion clips (BENCHMARKS.md):
//! `cargo run --release -p retro-anim --example encoder_table [-- <folder of clips>]`.
//!
//! Per clip: our bytes and errors at the default budget, metaforce's rules (`--baseline`), and
//! ours at the baseline's rotation error with a translation error of at most the smaller of the
//! baseline's and the default budget, with the size ratio. Errors are measured on the engine's
//! decode sampled at every original frame; translations at the default budget as Euclidean
//! distances (the default measure), the others per component (the README's measure).
//!
//! The budget "at the baseline's error" is the smaller of the baseline's error as this crate
//! measures it and the figure `tests-data/motion/README.md` gives for the clip (measured by the
//! independent tool that made the clips), so that our file is within the baseline's error by
//! either account.

#[path = "../benches/common/motion.rs"]
mod motion;

use retro_anim::encode::{encode_v2, floor, measure, EncodeOptions, Encoded, VectorNorm};
use std::time::Instant;

fn run(a: &retro_anim::Animation, opts: &EncodeOptions) -> (Encoded, f64) {
    let t = Instant::now();
    let e = encode_v2(a, opts, None).expect("encodes");
    (e, t.elapsed().as_secs_f64())
}

fn main() {
    motion::use_dir_from_args();
    println!("| clip | bones × frames | ours at 0.05° / 0.0005 (Euclidean) | metaforce rules (translation per component) | ours at the baseline's error (translation per component) | ratio |");
    println!("| --- | --- | --- | --- | --- | --- |");
    for name in motion::clip_names() {
        let a = motion::clip(&name);
        // A clip refused at the default budget is shown at its every-frame floor.
        let default = EncodeOptions::default();
        let t = Instant::now();
        let (ours, t_ours, note) = match encode_v2(&a, &default, None) {
            Ok(e) => (e, t.elapsed().as_secs_f64(), String::new()),
            Err(_) => {
                let fl = floor(&a, VectorNorm::Euclidean).expect("floor");
                let at = EncodeOptions {
                    max_rotation_error_deg: fl.rotation_deg,
                    ..default
                };
                let (e, t) = run(&a, &at);
                let note = format!(
                    "refused (floor {:.4}° at bone {} frame {}); at the floor: ",
                    fl.rotation_deg, fl.rotation_bone, fl.rotation_frame
                );
                (e, t, note)
            }
        };
        let mut base = motion::baseline(&a);
        let readme = motion::readme_rotation_error_deg(&name);
        let same = motion::budget_at_baseline(&name, &a, &base);
        let (at, t_at) = run(&a, &same);
        base.report = measure(&a, &base.anim, None, VectorNorm::Component).expect("measures");
        let r = |e: &Encoded| {
            format!(
                "{} B, {} of {} frames, {} bits/key, {:.4}° / {:.6}",
                e.report.bytes,
                e.report.frames_kept,
                e.report.frames_total,
                e.report.bits_per_key,
                e.report.max_rotation_error_deg,
                e.report.max_translation_error
            )
        };
        println!(
            "| {name} | {} × {} | {note}{} ({t_ours:.2} s) | {} (README: {}) | {} ({t_at:.2} s) | {:.3} |",
            a.channels.len(),
            a.frames.len(),
            r(&ours),
            r(&base),
            readme.map_or("no figure".into(), |e| format!("{e}°")),
            r(&at),
            at.report.bytes as f64 / base.report.bytes as f64
        );
    }
}
