//! `verify` over every format: the byte-exact rewrite, each format's engine rules, and for a
//! PAK every resource inside it, each finding naming the resource.

use super::AnyFile;
use crate::anim::verify::verify_against_skeleton;
use crate::check::Finding;
use crate::cinf::Cinf;
use crate::detect::Format;
use rayon::prelude::*;

/// What to check beyond the file itself.
#[derive(Debug, Clone, Copy, Default)]
pub struct VerifyOptions<'a> {
    /// The skeleton the animations (and skins) will play on: every animated bone must exist.
    pub skeleton: Option<&'a Cinf>,
}

fn roundtrip(written: Vec<u8>, original: &[u8]) -> Option<Finding> {
    (written != original)
        .then(|| Finding::error("roundtrip", 0, "rewriting the file differs from the input"))
}

impl AnyFile {
    /// Every broken rule, in the order the CLI prints them. `original` is the bytes the file was
    /// parsed from. An empty result means the file passes.
    pub fn verify(&self, original: &[u8], opts: &VerifyOptions<'_>) -> Vec<Finding> {
        let mut v = Vec::new();
        match self {
            AnyFile::Anim(a) => {
                v.extend(crate::anim::verify::verify(a, original));
                if let Some(c) = opts.skeleton {
                    v.extend(verify_against_skeleton(a, c));
                }
            }
            AnyFile::Cinf(c) => {
                v.extend(c.validate());
                v.extend(roundtrip(c.write(), original));
            }
            AnyFile::Evnt(e) => v.extend(roundtrip(e.write(), original)),
            AnyFile::Cmdl(m) => {
                v.extend(roundtrip(m.write(), original));
                v.extend(m.validate());
            }
            AnyFile::Cskr(k) => {
                v.extend(roundtrip(k.write(), original));
                v.extend(k.validate(opts.skeleton, None, None));
            }
            AnyFile::Ancs(a) => v.extend(roundtrip(a.write(), original)),
            AnyFile::Pak(p) => {
                v.extend(roundtrip(p.write(), original));
                v.extend(p.validate());
                v.extend(verify_resources(p));
            }
        }
        v
    }
}

/// Every resource of a known type, inflated and verified (in parallel); findings point at the
/// resource's table entry and name the resource and the inner offset.
fn verify_resources(pak: &crate::pak::Pak) -> Vec<Finding> {
    let game = pak.game();
    let found: Vec<Vec<Finding>> = (0..pak.resources().len())
        .into_par_iter()
        .map(|i| {
            let e = pak.resources()[i];
            let Some(format) = Format::from_fourcc(&e.kind.0) else {
                return Vec::new();
            };
            let at = pak.entry_offset(i);
            let name = format!("{} 0x{:08X}", e.kind.as_str(), e.id);
            let data = match pak.resource_data(i) {
                Ok(d) => d,
                Err(err) => {
                    return vec![Finding::error(
                        "resource-data",
                        at,
                        format!("{name}: {err}"),
                    )]
                }
            };
            match AnyFile::parse(&data, format, game) {
                Ok(file) => file
                    .verify(&data, &VerifyOptions::default())
                    .into_iter()
                    .map(|f| Finding {
                        offset: at,
                        message: format!("{name} at its byte 0x{:X}: {}", f.offset, f.message),
                        ..f
                    })
                    .collect(),
                Err(err) => vec![Finding::error(
                    "resource-parse",
                    at,
                    format!("{name}: {err}"),
                )],
            }
        })
        .collect();
    found.into_iter().flatten().collect()
}
