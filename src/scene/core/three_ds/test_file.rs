//! Writes small `.3ds` files in memory, for tests, examples and fuzzing seeds.

/// Appends a chunk with this id and body to `out`.
pub fn chunk(id: u16, body: &[u8]) -> Vec<u8> {
    let mut out = id.to_le_bytes().to_vec();
    out.extend_from_slice(&((body.len() + 6) as u32).to_le_bytes());
    out.extend_from_slice(body);
    out
}

/// Concatenates chunks.
pub fn cat(parts: &[Vec<u8>]) -> Vec<u8> {
    parts.concat()
}

/// A NUL-terminated string.
pub fn cstr(s: &str) -> Vec<u8> {
    let mut out = s.as_bytes().to_vec();
    out.push(0);
    out
}

/// Little-endian `f32`s.
pub fn floats(values: &[f32]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

/// Little-endian `u16`s.
pub fn shorts(values: &[u16]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

/// A unit cube object named `name`, vertices translated by `offset`, one material `mat`.
pub fn cube_object(name: &str, offset: [f32; 3], mat: &str) -> Vec<u8> {
    let mut verts = Vec::new();
    for i in 0..8u32 {
        let p = [(i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32];
        verts.extend_from_slice(&[p[0] + offset[0], p[1] + offset[1], p[2] + offset[2]]);
    }
    let quads: [[u16; 4]; 6] = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let mut faces = 12u16.to_le_bytes().to_vec();
    for q in quads {
        faces.extend(shorts(&[q[0], q[1], q[2], 7, q[0], q[2], q[3], 7]));
    }
    let group = cat(&[
        cstr(mat),
        shorts(&[12]),
        shorts(&(0..12).collect::<Vec<_>>()),
    ]);
    let smoothing: Vec<u8> = (0..6u32)
        .flat_map(|i| [1u32 << i, 1 << i])
        .flat_map(|v| v.to_le_bytes())
        .collect();
    faces.extend(chunk(0x4130, &group));
    faces.extend(chunk(0x4150, &smoothing));
    let mut points = 8u16.to_le_bytes().to_vec();
    points.extend(floats(&verts));
    let mut matrix = floats(&[1., 0., 0., 0., 1., 0., 0., 0., 1.]);
    matrix.extend(floats(&offset));
    let mesh = cat(&[
        chunk(0x4110, &points),
        chunk(0x4160, &matrix),
        chunk(0x4120, &faces),
    ]);
    chunk(0x4000, &cat(&[cstr(name), chunk(0x4100, &mesh)]))
}

/// A material with a name and a diffuse colour given as `u8` RGB.
pub fn material(name: &str, rgb: [u8; 3]) -> Vec<u8> {
    chunk(
        0xAFFF,
        &cat(&[
            chunk(0xA000, &cstr(name)),
            chunk(0xA020, &chunk(0x0011, &rgb)),
        ]),
    )
}

/// A whole file: version, editor chunk with the given contents, optional keyframer.
pub fn file(editor: &[Vec<u8>], keyframer: Option<Vec<u8>>) -> Vec<u8> {
    let mut body = chunk(0x0002, &3u32.to_le_bytes());
    body.extend(chunk(0x3D3D, &editor.concat()));
    if let Some(kf) = keyframer {
        body.extend(chunk(0xB000, &kf));
    }
    chunk(0x4D4D, &body)
}

/// A file with one red unit cube and no keyframer.
pub fn cube_file() -> Vec<u8> {
    file(
        &[
            material("RED", [255, 0, 0]),
            cube_object("Cube", [0.0; 3], "RED"),
        ],
        None,
    )
}
