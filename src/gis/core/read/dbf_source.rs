//! The view of a `.dbf` that the `dbase` crate reads: the corrected header from memory, then
//! the file's rows with every deletion flag shown as "live" and counted (see `dbf`).

use std::io::{self, Read, Seek, SeekFrom};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The `.dbf` as dBase is shown it: the corrected header, then the rows with every deletion
/// flag read as "live" (and counted).
pub(crate) struct DbfSource<R> {
    header: Vec<u8>,
    inner: R,
    pos: u64,
    inner_pos: Option<u64>,
    len: u64,
    record_bytes: u64,
    rows: u64,
    deleted: Arc<AtomicUsize>,
}

impl<R: Read + Seek> DbfSource<R> {
    /// A view of `inner` (`len` bytes) behind the corrected `header`; `rows` rows of
    /// `record_bytes` each follow it (`layout`), deletions are counted in `deleted`.
    pub fn new(
        header: Vec<u8>,
        inner: R,
        len: u64,
        layout: (u64, u64),
        deleted: Arc<AtomicUsize>,
    ) -> Self {
        let (record_bytes, rows) = layout;
        Self {
            header,
            inner,
            pos: 0,
            inner_pos: None,
            len,
            record_bytes: record_bytes.max(1),
            rows,
            deleted,
        }
    }

    fn flag_at(&self, pos: u64) -> bool {
        let rel = pos - self.header.len() as u64;
        rel.is_multiple_of(self.record_bytes) && rel / self.record_bytes < self.rows
    }

    fn sync(&mut self) -> io::Result<()> {
        if self.inner_pos != Some(self.pos) {
            self.inner.seek(SeekFrom::Start(self.pos))?;
            self.inner_pos = Some(self.pos);
        }
        Ok(())
    }
}

impl<R: Read + Seek> Read for DbfSource<R> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        if buf.is_empty() {
            return Ok(0);
        }
        let hl = self.header.len() as u64;
        if self.pos < hl {
            let start = self.pos as usize;
            let n = buf.len().min(self.header.len() - start);
            buf[..n].copy_from_slice(&self.header[start..start + n]);
            self.pos += n as u64;
            return Ok(n);
        }
        self.sync()?;
        let rel = self.pos - hl;
        let n = if self.flag_at(self.pos) {
            let n = self.inner.read(&mut buf[..1])?;
            if n == 1 && buf[0] == b'*' {
                self.deleted.fetch_add(1, Ordering::Relaxed);
                buf[0] = b' ';
            }
            n
        } else {
            let row_end = (rel / self.record_bytes + 1) * self.record_bytes - rel;
            let limit = if rel / self.record_bytes < self.rows {
                row_end as usize
            } else {
                buf.len()
            };
            let n = buf.len().min(limit);
            self.inner.read(&mut buf[..n])?
        };
        self.pos += n as u64;
        self.inner_pos = Some(self.pos);
        Ok(n)
    }
}

impl<R: Read + Seek> Seek for DbfSource<R> {
    fn seek(&mut self, to: SeekFrom) -> io::Result<u64> {
        let target = match to {
            SeekFrom::Start(p) => Some(p),
            SeekFrom::Current(d) => self.pos.checked_add_signed(d),
            SeekFrom::End(d) => self.len.checked_add_signed(d),
        };
        self.pos = target.ok_or_else(|| io::Error::from(io::ErrorKind::InvalidInput))?;
        Ok(self.pos)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Cursor;

    #[test]
    fn the_header_comes_from_memory_and_deletions_are_hidden_and_counted() {
        // A 4-byte "header", then two rows of 3 bytes, the second deleted, then junk.
        let file = b"HHHH ab*cdZ".to_vec();
        let deleted = Arc::new(AtomicUsize::new(0));
        let mut view = DbfSource::new(
            b"hhhh".to_vec(),
            Cursor::new(file),
            11,
            (3, 2),
            deleted.clone(),
        );
        let mut all = Vec::new();
        view.read_to_end(&mut all).unwrap();
        assert_eq!(all, b"hhhh ab cdZ");
        assert_eq!(deleted.load(Ordering::Relaxed), 1);
        assert_eq!(view.seek(SeekFrom::Start(5)).unwrap(), 5);
        let mut two = [0u8; 2];
        view.read_exact(&mut two).unwrap();
        assert_eq!(&two, b"ab");
        assert!(view.seek(SeekFrom::Current(-100)).is_err());
        assert_eq!(view.seek(SeekFrom::End(-1)).unwrap(), 10);
    }
}
