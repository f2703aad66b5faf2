//! Bad-input tests: every damaged file gives an error or a warning, never a panic, a hang or
//! an allocation sized by an unchecked count.

use super::test_file::*;
use super::*;

fn kf_node(id: u16, name: &str, parent: u16, pos: [f32; 3]) -> Vec<u8> {
    let mut hdr = cstr(name);
    hdr.extend(shorts(&[0x4000, 0, parent]));
    let mut track = shorts(&[0]);
    track.extend([0u8; 8]);
    track.extend(1u32.to_le_bytes());
    track.extend(0u32.to_le_bytes());
    track.extend(shorts(&[0]));
    track.extend(floats(&pos));
    chunk(
        0xB002,
        &cat(&[
            chunk(0xB030, &shorts(&[id])),
            chunk(0xB010, &hdr),
            chunk(0xB020, &track),
        ]),
    )
}

#[test]
fn empty_and_tiny_files_are_errors() {
    assert_eq!(parse(&[]), Err(ThreeDsError::Empty));
    assert_eq!(
        parse(&[0x4D, 0x4D, 6, 0, 0, 0]),
        Err(ThreeDsError::TooShort { len: 6 })
    );
    let not_3ds = chunk(0x1234, &[0; 20]);
    assert_eq!(
        parse(&not_3ds),
        Err(ThreeDsError::NotThreeDs { found: 0x1234 })
    );
}

#[test]
fn every_prefix_of_a_valid_file_parses_or_fails_cleanly() {
    let bytes = cube_file();
    let full = parse(&bytes).unwrap();
    assert!(full.warnings.is_empty(), "{:?}", full.warnings);
    for len in 0..bytes.len() {
        if let Ok(file) = parse(&bytes[..len]) {
            // A truncated file is reported, and whatever was recovered builds a scene.
            assert!(
                !file.warnings.is_empty() || len == bytes.len(),
                "prefix {len} silently accepted"
            );
            let _ = SceneGraph::build(&file, 0.0);
        }
    }
}

#[test]
fn child_longer_than_parent_is_clamped_with_a_warning() {
    let mut bytes = cube_file();
    // Grow the version chunk's length far past the main chunk.
    bytes[8..12].copy_from_slice(&1_000_000u32.to_le_bytes());
    let file = parse(&bytes).unwrap();
    assert!(file.warnings.iter().any(|w| w.message.contains("clamped")));
}

#[test]
fn counts_larger_than_the_data_are_errors() {
    let mut points = 60000u16.to_le_bytes().to_vec();
    points.extend(floats(&[0.0; 9]));
    let object = chunk(
        0x4000,
        &cat(&[cstr("big"), chunk(0x4100, &chunk(0x4110, &points))]),
    );
    let err = parse(&file(&[object], None)).unwrap_err();
    assert!(
        matches!(
            err,
            ThreeDsError::CountTooLarge {
                count: 60000,
                element_size: 12,
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn huge_key_counts_fail_before_allocating() {
    let mut track = shorts(&[0]);
    track.extend([0u8; 8]);
    track.extend(u32::MAX.to_le_bytes());
    let node = chunk(0xB002, &chunk(0xB020, &track));
    let err = parse(&file(&[], Some(node))).unwrap_err();
    assert!(
        matches!(
            err,
            ThreeDsError::CountTooLarge {
                count: 0xFFFF_FFFF,
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn face_indices_out_of_range_are_dropped_with_a_warning() {
    let mut points = 3u16.to_le_bytes().to_vec();
    points.extend(floats(&[0., 0., 0., 1., 0., 0., 0., 1., 0.]));
    let mut faces = 2u16.to_le_bytes().to_vec();
    faces.extend(shorts(&[0, 1, 2, 0, 0, 1, 9, 0]));
    let mesh = cat(&[chunk(0x4110, &points), chunk(0x4120, &faces)]);
    let object = chunk(0x4000, &cat(&[cstr("tri"), chunk(0x4100, &mesh)]));
    let parsed = parse(&file(&[object], None)).unwrap();
    assert_eq!(parsed.face_count(), 1);
    assert!(
        parsed
            .warnings
            .iter()
            .any(|w| w.message.contains("dropped"))
    );
}

#[test]
fn more_smoothing_entries_than_faces_is_an_error() {
    let mut points = 3u16.to_le_bytes().to_vec();
    points.extend(floats(&[0., 0., 0., 1., 0., 0., 0., 1., 0.]));
    let mut faces = 1u16.to_le_bytes().to_vec();
    faces.extend(shorts(&[0, 1, 2, 0]));
    faces.extend(chunk(0x4150, &[1, 0, 0, 0, 1, 0, 0, 0]));
    let mesh = cat(&[chunk(0x4110, &points), chunk(0x4120, &faces)]);
    let object = chunk(0x4000, &cat(&[cstr("tri"), chunk(0x4100, &mesh)]));
    assert_eq!(
        parse(&file(&[object], None)),
        Err(ThreeDsError::SmoothingOverflow {
            object: "tri".into(),
            entries: 2,
            faces: 1
        })
    );
}

#[test]
fn parent_cycles_and_self_parents_become_roots() {
    let kf = cat(&[
        kf_node(0, "a", 1, [1.0, 0.0, 0.0]),
        kf_node(1, "b", 0, [0.0, 1.0, 0.0]),
        kf_node(2, "c", 2, [0.0, 0.0, 1.0]),
    ]);
    let parsed = parse(&file(&[], Some(kf))).unwrap();
    let scene = SceneGraph::build(&parsed, 0.0);
    assert_eq!(scene.nodes.len(), 3);
    assert!(scene.nodes.iter().any(|n| n.parent.is_none()));
    for (i, n) in scene.nodes.iter().enumerate() {
        assert!(n.parent.is_none_or(|p| p < i), "parent after child");
    }
    assert!(
        scene
            .warnings
            .iter()
            .filter(|w| w.message.contains("loops"))
            .count()
            >= 2
    );
}

#[test]
fn deep_chains_are_cut_without_recursion() {
    let n = 20_000u16;
    let kf: Vec<u8> = (0..n)
        .flat_map(|i| {
            kf_node(
                i,
                &format!("n{i}"),
                if i == 0 { 0xFFFF } else { i - 1 },
                [1.0, 0.0, 0.0],
            )
        })
        .collect();
    let parsed = parse(&file(&[], Some(kf))).unwrap();
    let scene = SceneGraph::build(&parsed, 0.0);
    assert_eq!(scene.nodes.len(), usize::from(n));
    let depth = |mut i: usize| {
        let mut d = 0;
        while let Some(p) = scene.nodes[i].parent {
            i = p;
            d += 1;
        }
        d
    };
    assert!((0..scene.nodes.len()).all(|i| depth(i) <= scene::MAX_DEPTH + 1));
    assert!(scene.warnings.iter().any(|w| w.message.contains("deeper")));
}

#[test]
fn bit_flips_of_a_valid_file_never_panic() {
    let bytes = cat(&[cube_file()]);
    let mut state = 0x2545_F491_4F6C_DD1Du64;
    for _ in 0..4000 {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        let mut damaged = bytes.clone();
        let bit = (state % (damaged.len() as u64 * 8)) as usize;
        damaged[bit / 8] ^= 1 << (bit % 8);
        if let Ok(file) = parse(&damaged) {
            let _ = SceneGraph::build(&file, 0.0);
        }
    }
}
