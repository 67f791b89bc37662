//! One module per command: each reads its inputs, makes one library call and prints.

pub mod convert;
pub mod dump;
pub mod encode;
pub mod export_gltf;
pub mod extract;
pub mod import_gltf;
pub mod info;
pub mod pak;
pub mod pose;
pub mod preview;
pub mod stats;
pub mod verify;
pub mod view;
