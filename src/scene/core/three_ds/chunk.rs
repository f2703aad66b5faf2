//! Bounds-checked chunk reader (paper III.B a: "read ... block by block, judged by the block ID").
//!
//! A chunk is a `u16` id, a `u32` length that **includes** the 6-byte header, then data. The
//! reader never reads past the chunk it is in: a child whose length runs past its parent is
//! clamped to the parent and reported, as assimp does ("chunk overflow"); a length under 6 ends
//! the parent's child list, since no next header can be found. Every array read checks its count
//! against the bytes present before allocating.

use glam::Vec3;

use super::error::{ThreeDsError, Warning};

/// Size of a chunk header: `u16` id and `u32` length.
pub const HEADER_LEN: usize = 6;

/// One chunk: its id, where it starts in the file and its data (after the header).
#[derive(Debug, Clone, Copy)]
pub struct Chunk<'a> {
    /// Chunk id.
    pub id: u16,
    /// Offset of the header in the file.
    pub offset: usize,
    /// The chunk's bytes after the header, clamped to the parent.
    pub data: &'a [u8],
}

impl<'a> Chunk<'a> {
    /// A reader over this chunk's data.
    pub fn reader(&self) -> Reader<'a> {
        Reader {
            chunk: self.id,
            offset: self.offset,
            data: self.data,
            pos: 0,
        }
    }

    /// Iterates the sub-chunks that start `skip` bytes into this chunk's data.
    pub fn children<'w>(&self, skip: usize, warnings: &'w mut Vec<Warning>) -> Children<'a, 'w> {
        let skip = skip.min(self.data.len());
        Children {
            data: &self.data[skip..],
            base: self.offset + HEADER_LEN + skip,
            pos: 0,
            warnings,
        }
    }
}

/// Reads the top-level chunk of a file, failing if its header is unreadable.
/// The caller guarantees at least a header's worth of bytes.
pub fn root_chunk<'a>(
    bytes: &'a [u8],
    warnings: &mut Vec<Warning>,
) -> Result<Chunk<'a>, ThreeDsError> {
    if bytes.len() < HEADER_LEN {
        return Err(ThreeDsError::TooShort { len: bytes.len() });
    }
    let id = u16::from_le_bytes([bytes[0], bytes[1]]);
    let length = u32::from_le_bytes([bytes[2], bytes[3], bytes[4], bytes[5]]);
    if (length as usize) < HEADER_LEN {
        return Err(ThreeDsError::BadChunkLength {
            chunk: id,
            offset: 0,
            length,
            available: bytes.len(),
        });
    }
    let end = if length as usize > bytes.len() {
        warnings.push(Warning {
            offset: 0,
            message: format!(
                "main chunk claims {length} bytes but the file has {}; the file looks truncated, reading what is there",
                bytes.len()
            ),
        });
        bytes.len()
    } else {
        if (length as usize) < bytes.len() {
            warnings.push(Warning {
                offset: length as usize,
                message: format!(
                    "{} bytes after the main chunk ignored",
                    bytes.len() - length as usize
                ),
            });
        }
        length as usize
    };
    Ok(Chunk {
        id,
        offset: 0,
        data: &bytes[HEADER_LEN..end],
    })
}

/// Iterator over the sub-chunks in a run of bytes. Damage is reported into `warnings`.
pub struct Children<'a, 'w> {
    data: &'a [u8],
    base: usize,
    pos: usize,
    warnings: &'w mut Vec<Warning>,
}

impl<'a> Iterator for Children<'a, '_> {
    type Item = Chunk<'a>;

    fn next(&mut self) -> Option<Chunk<'a>> {
        let left = self.data.len() - self.pos;
        if left == 0 {
            return None;
        }
        let offset = self.base + self.pos;
        if left < HEADER_LEN {
            self.warnings.push(Warning {
                offset,
                message: format!("{left} trailing bytes too short for a chunk header ignored"),
            });
            self.pos = self.data.len();
            return None;
        }
        let h = &self.data[self.pos..];
        let id = u16::from_le_bytes([h[0], h[1]]);
        let length = u32::from_le_bytes([h[2], h[3], h[4], h[5]]) as usize;
        if length < HEADER_LEN {
            self.warnings.push(Warning {
                offset,
                message: format!(
                    "chunk 0x{id:04X} claims {length} bytes, less than its header; the rest of its parent is skipped"
                ),
            });
            self.pos = self.data.len();
            return None;
        }
        let end = if length > left {
            self.warnings.push(Warning {
                offset,
                message: format!(
                    "chunk 0x{id:04X} claims {length} bytes but its parent has {left} left; clamped"
                ),
            });
            self.data.len()
        } else {
            self.pos + length
        };
        let chunk = Chunk {
            id,
            offset,
            data: &self.data[self.pos + HEADER_LEN..end],
        };
        self.pos = end;
        Some(chunk)
    }
}

/// A cursor over one chunk's data. Every read is bounds-checked against the chunk.
#[derive(Debug, Clone)]
pub struct Reader<'a> {
    chunk: u16,
    offset: usize,
    data: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    /// Bytes read so far.
    pub fn position(&self) -> usize {
        self.pos
    }

    /// Bytes not yet read.
    pub fn remaining(&self) -> usize {
        self.data.len() - self.pos
    }

    fn truncated(&self, needed: usize) -> ThreeDsError {
        ThreeDsError::Truncated {
            chunk: self.chunk,
            offset: self.offset,
            needed: self.pos + needed,
            available: self.data.len(),
        }
    }

    /// Takes the next `n` bytes.
    pub fn bytes(&mut self, n: usize) -> Result<&'a [u8], ThreeDsError> {
        if self.remaining() < n {
            return Err(self.truncated(n));
        }
        let out = &self.data[self.pos..self.pos + n];
        self.pos += n;
        Ok(out)
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N], ThreeDsError> {
        let mut out = [0; N];
        out.copy_from_slice(self.bytes(N)?);
        Ok(out)
    }

    /// Reads a little-endian `u16`.
    pub fn u16(&mut self) -> Result<u16, ThreeDsError> {
        self.array().map(u16::from_le_bytes)
    }

    /// Reads a little-endian `u32`.
    pub fn u32(&mut self) -> Result<u32, ThreeDsError> {
        self.array().map(u32::from_le_bytes)
    }

    /// Reads a little-endian `f32`.
    pub fn f32(&mut self) -> Result<f32, ThreeDsError> {
        self.array().map(f32::from_le_bytes)
    }

    /// Reads a little-endian `f64`.
    pub fn f64(&mut self) -> Result<f64, ThreeDsError> {
        self.array().map(f64::from_le_bytes)
    }

    /// Reads three `f32` as a vector.
    pub fn vec3(&mut self) -> Result<Vec3, ThreeDsError> {
        Ok(Vec3::new(self.f32()?, self.f32()?, self.f32()?))
    }

    /// Reads a NUL-terminated string, decoded as Latin-1 (3D Studio is a DOS program).
    ///
    /// A string without a terminator takes the rest of the chunk and is reported.
    pub fn cstring(&mut self, warnings: &mut Vec<Warning>) -> String {
        let rest = &self.data[self.pos..];
        let (text, used) = match rest.iter().position(|&b| b == 0) {
            Some(nul) => (&rest[..nul], nul + 1),
            None => {
                warnings.push(Warning {
                    offset: self.offset,
                    message: format!(
                        "string in chunk 0x{:04X} has no terminator; the rest of the chunk is taken",
                        self.chunk
                    ),
                });
                (rest, rest.len())
            }
        };
        self.pos += used;
        text.iter().map(|&b| char::from(b)).collect()
    }

    /// Checks that `count` elements of `element_size` bytes follow, before anything is allocated.
    pub fn check_count(&self, count: usize, element_size: usize) -> Result<(), ThreeDsError> {
        let needed = count as u64 * element_size as u64;
        if needed > self.remaining() as u64 {
            return Err(ThreeDsError::CountTooLarge {
                chunk: self.chunk,
                offset: self.offset,
                count: count as u64,
                element_size,
                available: self.remaining(),
            });
        }
        Ok(())
    }

    /// Reads a `u16` count and returns the `element_size`-byte elements that follow, checked
    /// against the chunk first: the fast path for big arrays.
    pub fn counted_bytes(
        &mut self,
        element_size: usize,
    ) -> Result<core::slice::ChunksExact<'a, u8>, ThreeDsError> {
        let count = usize::from(self.u16()?);
        self.check_count(count, element_size)?;
        Ok(self.bytes(count * element_size)?.chunks_exact(element_size))
    }

    /// Reads a `u16` count followed by that many elements of `element_size` bytes each.
    pub fn counted<T>(
        &mut self,
        element_size: usize,
        mut read: impl FnMut(&mut Self) -> Result<T, ThreeDsError>,
    ) -> Result<Vec<T>, ThreeDsError> {
        let count = usize::from(self.u16()?);
        self.check_count(count, element_size)?;
        let mut out = Vec::with_capacity(count);
        for _ in 0..count {
            out.push(read(self)?);
        }
        Ok(out)
    }
}

/// The little-endian `f32` at byte `i` of `bytes` (the caller checked the length).
pub fn f32_at(bytes: &[u8], i: usize) -> f32 {
    f32::from_le_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]])
}

/// The little-endian `u16` at byte `i` of `bytes` (the caller checked the length).
pub fn u16_at(bytes: &[u8], i: usize) -> u16 {
    u16::from_le_bytes([bytes[i], bytes[i + 1]])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chunk_bytes(id: u16, body: &[u8]) -> Vec<u8> {
        let mut out = id.to_le_bytes().to_vec();
        out.extend_from_slice(&((body.len() + HEADER_LEN) as u32).to_le_bytes());
        out.extend_from_slice(body);
        out
    }

    #[test]
    fn children_are_clamped_to_the_parent() {
        let mut inner = chunk_bytes(0x0002, &[1, 0, 0, 0]);
        // Claim 100 bytes for the second child although only 6 + 2 follow.
        inner.extend_from_slice(&0x0100u16.to_le_bytes());
        inner.extend_from_slice(&100u32.to_le_bytes());
        inner.extend_from_slice(&[9, 9]);
        let parent = Chunk {
            id: 0x4D4D,
            offset: 0,
            data: &inner,
        };
        let mut warnings = Vec::new();
        let kids: Vec<_> = parent.children(0, &mut warnings).collect();
        assert_eq!(kids.len(), 2);
        assert_eq!(kids[0].data, &[1, 0, 0, 0]);
        assert_eq!(kids[1].data, &[9, 9]);
        assert_eq!(warnings.len(), 1);
        assert!(warnings[0].message.contains("clamped"));
    }

    #[test]
    fn a_length_below_the_header_stops_the_list() {
        let mut inner = 0x4110u16.to_le_bytes().to_vec();
        inner.extend_from_slice(&3u32.to_le_bytes());
        inner.extend_from_slice(&chunk_bytes(0x4120, &[0, 0]));
        let parent = Chunk {
            id: 0x4100,
            offset: 0,
            data: &inner,
        };
        let mut warnings = Vec::new();
        assert_eq!(parent.children(0, &mut warnings).count(), 0);
        assert_eq!(warnings.len(), 1);
    }

    #[test]
    fn counts_are_checked_before_allocating() {
        let data = [0xFF, 0xFF, 1, 2, 3];
        let chunk = Chunk {
            id: 0x4110,
            offset: 40,
            data: &data,
        };
        let err = chunk.reader().counted(12, |r| r.vec3()).unwrap_err();
        assert_eq!(
            err,
            ThreeDsError::CountTooLarge {
                chunk: 0x4110,
                offset: 40,
                count: 65535,
                element_size: 12,
                available: 3
            }
        );
    }

    #[test]
    fn strings_without_terminator_are_reported() {
        let data = *b"abc";
        let chunk = Chunk {
            id: 0xA000,
            offset: 0,
            data: &data,
        };
        let mut warnings = Vec::new();
        let mut reader = chunk.reader();
        assert_eq!(reader.cstring(&mut warnings), "abc");
        assert_eq!(reader.remaining(), 0);
        assert_eq!(warnings.len(), 1);
    }
}
