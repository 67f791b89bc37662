//! glTF 2.0 export (being written).
