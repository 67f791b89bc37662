//! Quick looks at a clip before opening Blender: the posed skeleton as a stick figure, drawn with
//! tiny-skia, as an animated GIF (every frame slot) or a PNG contact sheet of N evenly spaced
//! frames. Poses come from [`retro_anim::pose::pose`], so the picture is what `retroanim pose`
//! prints.

use crate::export::every_frame_times;
use crate::ExportError;
use retro_anim::animation::Animation;
use retro_anim::cinf::Cinf;
use retro_anim::pose::{bone_order, pose, PoseMode, ROOT_MOTION_BONE};
use retro_anim::sample::Interpolation;
use std::collections::HashMap;
use tiny_skia::{
    Color, FillRule, LineCap, Paint, PathBuilder, Pixmap, PixmapPaint, Rect, Stroke, Transform,
};

/// Largest width or height of one frame, in pixels.
pub const MAX_IMAGE_SIDE: u32 = crate::MAX_IMAGE_SIDE;
/// Most frames an animated GIF gets; longer clips skip frames evenly.
pub const MAX_GIF_FRAMES: usize = 600;
/// Most cells a contact sheet gets.
pub const MAX_SHEET_CELLS: usize = 100;
/// Most pixels a contact sheet gets (256 MiB of RGBA).
pub const MAX_SHEET_PIXELS: u64 = 64 << 20;

/// Where the camera looks from (Retro axes: Z up, the character faces +Y).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum View {
    /// From +Y looking back at the character's face; Z up on screen.
    #[default]
    Front,
    /// From +X (the character's right); the character faces right on screen.
    Side,
    /// From above (+Z); forward (+Y) is up on screen.
    Top,
}

impl View {
    /// Screen right, screen up and nearness to the camera of a model-space point.
    fn project(self, p: [f32; 3]) -> [f32; 3] {
        let [x, y, z] = p;
        match self {
            View::Front => [-x, z, y],
            View::Side => [y, z, x],
            View::Top => [x, y, z],
        }
    }
}

/// How previews are drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PreviewOptions {
    /// Camera direction.
    pub view: View,
    /// Frame (or cell) width in pixels.
    pub width: u32,
    /// Frame (or cell) height in pixels.
    pub height: u32,
    /// Bone 3 as root motion only (engine) or applied (baked).
    pub pose_mode: PoseMode,
    /// Blend between keys.
    pub interpolation: Interpolation,
}

impl Default for PreviewOptions {
    fn default() -> Self {
        PreviewOptions {
            view: View::Front,
            width: 320,
            height: 320,
            pose_mode: PoseMode::Engine,
            interpolation: Interpolation::Engine,
        }
    }
}

/// The projected figure at each time, framed once for the whole clip so motion shows.
struct Figure {
    ids: Vec<u32>,
    parents: Vec<Option<usize>>,
    /// Per time, per bone: screen x, screen y, nearness (None when not finite).
    frames: Vec<Vec<Option<[f32; 3]>>>,
    times: Vec<f32>,
    /// Screen-space bounds: min x, max x, min y, max y, min nearness, max nearness.
    bounds: [f32; 6],
}

fn figure(anim: &Animation, cinf: &Cinf, times: Vec<f32>, opts: &PreviewOptions) -> Figure {
    let ids = bone_order(cinf);
    let index: HashMap<u32, usize> = ids.iter().enumerate().map(|(i, &id)| (id, i)).collect();
    let parents = ids
        .iter()
        .map(|&id| cinf.parent_of(id).and_then(|p| index.get(&p).copied()))
        .collect();
    let mut bounds = [
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::INFINITY,
        f32::NEG_INFINITY,
    ];
    let frames: Vec<Vec<Option<[f32; 3]>>> = times
        .iter()
        .map(|&t| {
            pose(anim, cinf, t, opts.pose_mode, opts.interpolation)
                .into_iter()
                .map(|b| {
                    let p = opts.view.project(b.model_translation);
                    if !p.iter().all(|c| c.is_finite()) {
                        return None;
                    }
                    for k in 0..3 {
                        bounds[2 * k] = bounds[2 * k].min(p[k]);
                        bounds[2 * k + 1] = bounds[2 * k + 1].max(p[k]);
                    }
                    Some(p)
                })
                .collect()
        })
        .collect();
    Figure {
        ids,
        parents,
        frames,
        times,
        bounds,
    }
}

fn check_size(w: u32, h: u32) -> Result<(), ExportError> {
    if w == 0 || h == 0 || w > MAX_IMAGE_SIDE || h > MAX_IMAGE_SIDE {
        return Err(ExportError::BadSize {
            width: w,
            height: h,
        });
    }
    Ok(())
}

fn rgb(r: u8, g: u8, b: u8) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color_rgba8(r, g, b, 255);
    p.anti_alias = true;
    p
}

impl Figure {
    /// Draws frame `f` into a `w`×`h` pixmap.
    fn draw(&self, f: usize, w: u32, h: u32) -> Option<Pixmap> {
        let mut px = Pixmap::new(w, h)?;
        px.fill(Color::from_rgba8(30, 33, 48, 255));
        let (wf, hf) = (w as f32, h as f32);
        let margin = 0.08 * wf.min(hf);
        let [x0, x1, y0, y1, n0, n1] = self.bounds;
        let (bw, bh) = (x1 - x0, y1 - y0);
        let scale = if bw.is_finite() && bh.is_finite() && (bw > 0.0 || bh > 0.0) {
            let sx = if bw > 0.0 {
                (wf - 2.0 * margin) / bw
            } else {
                f32::INFINITY
            };
            let sy = if bh > 0.0 {
                (hf - 2.0 * margin) / bh
            } else {
                f32::INFINITY
            };
            sx.min(sy)
        } else {
            1.0
        };
        let (cx, cy) = if bw.is_finite() {
            ((x0 + x1) / 2.0, (y0 + y1) / 2.0)
        } else {
            (0.0, 0.0)
        };
        let to_screen = |p: [f32; 3]| {
            (
                wf / 2.0 + (p[0] - cx) * scale,
                hf / 2.0 - (p[1] - cy) * scale,
            )
        };
        let line_w = (wf.min(hf) / 110.0).max(1.5);
        // The floor (model z = 0) in side views, the origin in the top view: a reference for
        // root motion.
        let grid = rgb(60, 66, 90);
        let thin = Stroke {
            width: 1.0,
            ..Stroke::default()
        };
        let (ox, oy) = to_screen([0.0, 0.0, 0.0]);
        let mut pb = PathBuilder::new();
        pb.move_to(0.0, oy);
        pb.line_to(wf, oy);
        pb.move_to(ox, 0.0);
        pb.line_to(ox, hf);
        if let Some(path) = pb.finish() {
            px.stroke_path(&path, &grid, &thin, Transform::identity(), None);
        }
        let frame = self.frames.get(f)?;
        // Far bones first, so near ones draw on top; brightness says how near.
        let mut order: Vec<usize> = (0..frame.len()).collect();
        order.sort_by(|&a, &b| {
            let na = frame[a].map_or(f32::NEG_INFINITY, |p| p[2]);
            let nb = frame[b].map_or(f32::NEG_INFINITY, |p| p[2]);
            na.total_cmp(&nb)
        });
        let near = |n: f32| {
            if n1 > n0 {
                ((n - n0) / (n1 - n0)).clamp(0.0, 1.0)
            } else {
                1.0
            }
        };
        let stroke = Stroke {
            width: line_w,
            line_cap: LineCap::Round,
            ..Stroke::default()
        };
        for &i in &order {
            let (Some(p), Some(parent)) = (frame[i], self.parents[i]) else {
                continue;
            };
            let Some(q) = frame.get(parent).copied().flatten() else {
                continue;
            };
            let k = 0.55 + 0.45 * near((p[2] + q[2]) / 2.0);
            let paint = rgb((110.0 * k) as u8, (190.0 * k) as u8, (255.0 * k) as u8);
            let (a, b) = (to_screen(q), to_screen(p));
            let mut pb = PathBuilder::new();
            pb.move_to(a.0, a.1);
            pb.line_to(b.0, b.1);
            if let Some(path) = pb.finish() {
                px.stroke_path(&path, &paint, &stroke, Transform::identity(), None);
            }
        }
        for &i in &order {
            let Some(p) = frame[i] else { continue };
            let (x, y) = to_screen(p);
            let k = 0.6 + 0.4 * near(p[2]);
            let paint = if self.ids[i] == ROOT_MOTION_BONE {
                rgb(255, 160, 60)
            } else {
                rgb((245.0 * k) as u8, (245.0 * k) as u8, (235.0 * k) as u8)
            };
            if let Some(c) = PathBuilder::from_circle(x, y, line_w * 1.1) {
                px.fill_path(&c, &paint, FillRule::Winding, Transform::identity(), None);
            }
        }
        // Progress along the clip.
        let last = self.times.last().copied().unwrap_or(0.0);
        let t = self.times.get(f).copied().unwrap_or(0.0);
        let frac = if last > 0.0 {
            (t / last).clamp(0.0, 1.0)
        } else {
            0.0
        };
        if let Some(r) = Rect::from_xywh(0.0, hf - 3.0, (wf * frac).max(1.0), 3.0) {
            px.fill_rect(r, &rgb(255, 160, 60), Transform::identity(), None);
        }
        Some(px)
    }
}

fn gif_error(e: gif::EncodingError) -> ExportError {
    ExportError::Encode(e.to_string())
}

/// An animated, looping GIF of every frame slot (at most [`MAX_GIF_FRAMES`], evenly skipped
/// beyond), timed by the key interval. A clip without keys gives one frame of the rest pose.
pub fn render_gif(
    anim: &Animation,
    cinf: &Cinf,
    opts: &PreviewOptions,
) -> Result<Vec<u8>, ExportError> {
    check_size(opts.width, opts.height)?;
    let mut times = every_frame_times(anim);
    if times.len() > MAX_GIF_FRAMES {
        let step = times.len().div_ceil(MAX_GIF_FRAMES);
        times = times.into_iter().step_by(step).collect();
    }
    if times.is_empty() {
        times.push(0.0);
    }
    let fig = figure(anim, cinf, times, opts);
    let (w16, h16) = match (u16::try_from(opts.width), u16::try_from(opts.height)) {
        (Ok(w), Ok(h)) => (w, h),
        _ => {
            return Err(ExportError::BadSize {
                width: opts.width,
                height: opts.height,
            })
        }
    };
    let mut out = Vec::new();
    {
        let mut enc = gif::Encoder::new(&mut out, w16, h16, &[]).map_err(gif_error)?;
        enc.set_repeat(gif::Repeat::Infinite).map_err(gif_error)?;
        // Delays are whole centiseconds: round the running time, not each step, so the clip
        // keeps its length.
        let cs = |t: f32| (f64::from(t) * 100.0).round();
        let step = if fig.times.len() > 1 {
            f64::from(fig.times[1] - fig.times[0]) * 100.0
        } else {
            10.0
        };
        for f in 0..fig.times.len() {
            let Some(px) = fig.draw(f, opts.width, opts.height) else {
                return Err(ExportError::BadSize {
                    width: opts.width,
                    height: opts.height,
                });
            };
            let mut rgba = px.data().to_vec();
            let mut frame = gif::Frame::from_rgba_speed(w16, h16, &mut rgba, 10);
            let delay = match fig.times.get(f + 1) {
                Some(&next) => cs(next) - cs(fig.times[f]),
                None => step.round(),
            };
            // Viewers treat delays under 2 cs as "as fast as possible" (often 10 cs).
            frame.delay = delay.clamp(2.0, 65535.0) as u16;
            enc.write_frame(&frame).map_err(gif_error)?;
        }
    }
    Ok(out)
}

/// A PNG contact sheet: `cells` frames evenly spaced from the first to the last frame slot,
/// left to right and top to bottom in a near-square grid; each cell is `width`×`height`.
pub fn render_sheet(
    anim: &Animation,
    cinf: &Cinf,
    opts: &PreviewOptions,
    cells: usize,
) -> Result<Vec<u8>, ExportError> {
    check_size(opts.width, opts.height)?;
    let cells = cells.clamp(1, MAX_SHEET_CELLS);
    let last = every_frame_times(anim).last().copied().unwrap_or(0.0);
    let times: Vec<f32> = (0..cells)
        .map(|i| {
            if cells == 1 {
                0.0
            } else {
                last * i as f32 / (cells - 1) as f32
            }
        })
        .collect();
    let fig = figure(anim, cinf, times, opts);
    let cols = (1..=cells).find(|c| c * c >= cells).unwrap_or(cells);
    let rows = cells.div_ceil(cols);
    let (w, h) = (opts.width, opts.height);
    let too_big = ExportError::BadSize {
        width: w.saturating_mul(cols as u32),
        height: h.saturating_mul(rows as u32),
    };
    let (Some(sw), Some(sh)) = (w.checked_mul(cols as u32), h.checked_mul(rows as u32)) else {
        return Err(too_big);
    };
    if u64::from(sw) * u64::from(sh) > MAX_SHEET_PIXELS {
        return Err(too_big);
    }
    let mut sheet = Pixmap::new(sw, sh).ok_or(too_big.clone())?;
    sheet.fill(Color::from_rgba8(12, 13, 20, 255));
    for f in 0..cells {
        let cell = fig.draw(f, w, h).ok_or(too_big.clone())?;
        let (c, r) = (f % cols, f / cols);
        sheet.draw_pixmap(
            (c as u32 * w) as i32,
            (r as u32 * h) as i32,
            cell.as_ref(),
            &PixmapPaint::default(),
            Transform::identity(),
            None,
        );
    }
    // A one-pixel gutter between cells.
    let gutter = rgb(12, 13, 20);
    for c in 1..cols {
        if let Some(r) = Rect::from_xywh((c as u32 * w) as f32 - 1.0, 0.0, 1.0, sh as f32) {
            sheet.fill_rect(r, &gutter, Transform::identity(), None);
        }
    }
    for r in 1..rows {
        if let Some(rc) = Rect::from_xywh(0.0, (r as u32 * h) as f32 - 1.0, sw as f32, 1.0) {
            sheet.fill_rect(rc, &gutter, Transform::identity(), None);
        }
    }
    sheet
        .encode_png()
        .map_err(|e| ExportError::Encode(e.to_string()))
}
