// SPDX-License-Identifier: GPL-3.0-or-later
//! The C++ mirror (foam-bridge/include/tandem_channel.h) must agree with layout.rs: sizes,
//! field offsets, magic, version, array ids and array shapes (components, element type,
//! direction), and the header fields each side writes (taken from TCP frames), as compiled by the
//! same g++ that builds the solver.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::Command;
use tandem_channel::layout::{self, ArrayDesc, ArrayId, Header, Message};

fn cpp_report() -> BTreeMap<String, u64> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let include = root.join("foam-bridge/include");
    let dir = std::env::temp_dir().join(format!("tandem-layout-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut src = String::from("#include \"tandem_channel.h\"\n#include <cstdio>\nusing namespace tandem;\n");
    src += "#define F(S, m) std::printf(#S \".\" #m \" %zu\\n\", offsetof(S, m));\nint main() {\n";
    for (name, _) in layout::header_offsets() {
        src += &format!("F(Header, {name})\n");
    }
    for (name, _) in layout::array_desc_offsets() {
        src += &format!("F(ArrayDesc, {name})\n");
    }
    for (name, _) in layout::message_offsets() {
        src += &format!("F(Message, {name})\n");
    }
    src += "std::printf(\"sizeof.Header %zu\\nsizeof.ArrayDesc %zu\\nsizeof.Message %zu\\n\", sizeof(Header), sizeof(ArrayDesc), sizeof(Message));\n";
    src += "std::printf(\"MAGIC %llu\\nVERSION %u\\n\", (unsigned long long)MAGIC, VERSION);\n";
    for id in ArrayId::ALL {
        src += &format!("std::printf(\"id.{id:?} %u\\n\", (unsigned){});\n", cpp_id_name(id));
    }
    // Shapes: one line per ARRAY_SHAPES entry, keyed by the numeric id (a missing or doubled
    // entry shows up as a difference).
    src += "for (const ArrayShape& a : ARRAY_SHAPES) std::printf(\"shape.%u %u\\n\", (unsigned)a.id, \
            (unsigned)(a.ncomp * 100 + a.elem * 10 + a.direction));\n";
    src += "std::printf(\"shapes %zu\\n\", sizeof(ARRAY_SHAPES) / sizeof(ARRAY_SHAPES[0]));\n";
    src += "for (const FieldSpan& f : COUPLER_FIELDS) std::printf(\"fields.coupler.%zu %zu\\n\", f.offset, f.bytes);\n";
    src += "for (const FieldSpan& f : PEER_FIELDS) std::printf(\"fields.peer.%zu %zu\\n\", f.offset, f.bytes);\n";
    src += "return 0; }\n";
    let cpp = dir.join("layout.cpp");
    std::fs::write(&cpp, src).unwrap();
    let exe = dir.join("layout");
    let out = Command::new("g++")
        .args(["-std=c++11", "-Wall", "-o"])
        .arg(&exe)
        .arg("-I")
        .arg(&include)
        .arg(&cpp)
        .output()
        .expect("g++ must be installed (scripts/install-deps.sh)");
    assert!(out.status.success(), "g++ failed:\n{}", String::from_utf8_lossy(&out.stderr));
    let run = Command::new(&exe).output().unwrap();
    let text = String::from_utf8(run.stdout).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    text.lines()
        .map(|l| {
            let (k, v) = l.split_once(' ').unwrap();
            (k.to_string(), v.parse().unwrap())
        })
        .collect()
}

/// The C++ enumerator for each id: SCREAMING_SNAKE of the Rust name.
fn cpp_id_name(id: ArrayId) -> String {
    let rust = format!("{id:?}");
    let mut out = String::new();
    for (i, c) in rust.chars().enumerate() {
        if c.is_uppercase() && i > 0 {
            out.push('_');
        }
        out.push(c.to_ascii_uppercase());
    }
    // Names that differ from the mechanical rule.
    match out.as_str() {
        "VOID_FRACTION" => "VOIDFRACTION".into(),
        "F_EXPLICIT" | "US" => out,
        _ => out,
    }
}

#[test]
fn layout_matches_cpp() {
    let cpp = cpp_report();
    let mut expected: BTreeMap<String, u64> = BTreeMap::new();
    for (n, o) in layout::header_offsets() {
        expected.insert(format!("Header.{n}"), o as u64);
    }
    for (n, o) in layout::array_desc_offsets() {
        expected.insert(format!("ArrayDesc.{n}"), o as u64);
    }
    for (n, o) in layout::message_offsets() {
        expected.insert(format!("Message.{n}"), o as u64);
    }
    expected.insert("sizeof.Header".into(), std::mem::size_of::<Header>() as u64);
    expected.insert("sizeof.ArrayDesc".into(), std::mem::size_of::<ArrayDesc>() as u64);
    expected.insert("sizeof.Message".into(), std::mem::size_of::<Message>() as u64);
    expected.insert("MAGIC".into(), layout::MAGIC);
    expected.insert("VERSION".into(), layout::VERSION as u64);
    for id in ArrayId::ALL {
        expected.insert(format!("id.{id:?}"), id as u64);
        let (ncomp, elem, dir) = id.shape();
        expected.insert(format!("shape.{}", id as u32), (ncomp * 100 + elem as u32 * 10 + dir as u32) as u64);
    }
    expected.insert("shapes".into(), ArrayId::ALL.len() as u64);
    for (side, dir) in [("coupler", layout::Direction::ToPeer), ("peer", layout::Direction::FromPeer)] {
        for &(offset, bytes) in layout::header_fields_written(dir) {
            expected.insert(format!("fields.{side}.{offset}"), bytes as u64);
        }
    }
    assert_eq!(cpp, expected, "C++ header and layout.rs disagree");
}
