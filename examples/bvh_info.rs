//! Prints one JSON line per BVH file: joint, End Site and channel counts, frames actually
//! read, frame time, the first root's channel order, and the parse error (null on success).
//!
//! ```text
//! cargo run --release --example bvh_info -- FILE...
//! ```

use bevy_walkthrough::rig::bvh::{Bvh, parse_with_warnings};

fn main() {
    let files: Vec<String> = std::env::args().skip(1).collect();
    if files.is_empty() {
        eprintln!("usage: bvh_info FILE...");
        std::process::exit(2);
    }
    for file in files {
        let result = std::fs::read(&file)
            .map_err(|e| e.to_string())
            .and_then(|bytes| parse_with_warnings(&bytes).map_err(|e| e.to_string()));
        match result {
            Ok((bvh, warnings)) => {
                for w in &warnings {
                    eprintln!("{file}: warning: {w}");
                }
                println!("{}", info_line(&file, &bvh));
            }
            Err(e) => println!(
                "{{\"file\":{},\"joints\":null,\"end_sites\":null,\"channels\":null,\"frames\":null,\
                 \"frame_time\":null,\"root_channels\":null,\"error\":{}}}",
                json_string(&file),
                json_string(&e)
            ),
        }
    }
}

/// The JSON line of a parsed file.
fn info_line(file: &str, bvh: &Bvh) -> String {
    let root_channels: Vec<String> = bvh
        .roots()
        .first()
        .map(|&r| {
            bvh.joints[r]
                .channels
                .iter()
                .map(|c| json_string(c.name()))
                .collect()
        })
        .unwrap_or_default();
    format!(
        "{{\"file\":{},\"joints\":{},\"end_sites\":{},\"channels\":{},\"frames\":{},\"frame_time\":{},\
         \"root_channels\":[{}],\"error\":null}}",
        json_string(file),
        bvh.joints.len(),
        bvh.end_site_count(),
        bvh.channel_count(),
        bvh.frame_count,
        bvh.frame_time,
        root_channels.join(",")
    )
}

/// A JSON string literal.
fn json_string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}
