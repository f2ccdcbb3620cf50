//! numpy's `.npy` arrays and `.npz` archives, written for `numpy.load`.
//!
//! An `.npy` file (format version 1.0) is the magic `\x93NUMPY`, the version bytes 1, 0, the
//! header's length as a little-endian u16, the header (a Python dict literal
//! `{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }` padded with spaces and ended by
//! a newline so that the data start at a multiple of 64 bytes), then the data in C order.
//! An `.npz` archive is a zip of such files, one an array, named `NAME.npy`; entries are stored
//! (not compressed), as `numpy.savez` writes them, and an entry of 4 GiB or more is a zip64 one.

use std::io::{Seek, SeekFrom, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, ZipWriter};

/// The magic of an `.npy` file, then its format version 1.0.
const MAGIC: &[u8; 8] = b"\x93NUMPY\x01\x00";
/// The data of an `.npy` file start at a multiple of this many bytes.
const ALIGN: usize = 64;

/// The element type of an array (all little-endian).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dtype {
    /// `<f4`, IEEE single precision
    F32,
    /// `<f8`, IEEE double precision
    F64,
    /// `<UN`: N code points, each a u32 (UTF-32), NUL-padded (numpy strips trailing NULs)
    Unicode(usize),
}

impl Dtype {
    /// The `descr` numpy reads.
    pub fn descr(self) -> String {
        match self {
            Dtype::F32 => "<f4".to_string(),
            Dtype::F64 => "<f8".to_string(),
            Dtype::Unicode(n) => format!("<U{n}"),
        }
    }

    /// Bytes of one element.
    pub fn size(self) -> usize {
        match self {
            Dtype::F32 => 4,
            Dtype::F64 => 8,
            Dtype::Unicode(n) => 4 * n,
        }
    }
}

/// The header of an `.npy` file of a C-order array of `dtype` and `shape` (`[]` for a 0-d
/// array): magic, version 1.0, length, dict, padded to `ALIGN` bytes.
pub fn header(dtype: Dtype, shape: &[usize]) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(ToString::to_string).collect();
    // a one-element tuple needs its trailing comma
    let shape = match dims.len() {
        1 => format!("({},)", dims[0]),
        _ => format!("({})", dims.join(", ")),
    };
    let mut dict = format!(
        "{{'descr': '{}', 'fortran_order': False, 'shape': {shape}, }}",
        dtype.descr()
    );
    let fixed = MAGIC.len() + 2;
    // spaces, then the newline that ends the header
    let total = (fixed + dict.len() + 1).next_multiple_of(ALIGN);
    dict.extend(std::iter::repeat_n(' ', total - fixed - dict.len() - 1));
    dict.push('\n');
    let len = u16::try_from(dict.len()).expect("a header of a few dimensions is far below 64 KiB");
    let mut bytes = Vec::with_capacity(total);
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(&len.to_le_bytes());
    bytes.extend_from_slice(dict.as_bytes());
    bytes
}

/// An `.npz` archive being written into `W`: add arrays with [`Npz::array`] (and its shorthands
/// [`Npz::f64s`], [`Npz::text`]), then [`Npz::finish`]. An archive dropped unfinished (an error
/// on the way) writes nothing more: the zip writer's own drop would write the central directory
/// and print its failure, a full disk's, on stderr.
pub struct Npz<W: Write + Seek> {
    /// the archive; `None` only while [`Npz::finish`] takes it
    zip: Option<ZipWriter<Abandonable<W>>>,
    /// set when the archive is dropped unfinished, or a write into `W` failed
    abandoned: Arc<AtomicBool>,
}

impl<W: Write + Seek> Npz<W> {
    /// An empty archive at the start of `writer`.
    pub fn new(writer: W) -> Self {
        let abandoned = Arc::new(AtomicBool::new(false));
        let inner = Abandonable {
            inner: writer,
            abandoned: Arc::clone(&abandoned),
            at: 0,
            end: 0,
        };
        Self {
            zip: Some(ZipWriter::new(inner)),
            abandoned,
        }
    }

    fn zip(&mut self) -> &mut ZipWriter<Abandonable<W>> {
        self.zip.as_mut().expect("taken only by finish")
    }

    /// Start the entry `NAME.npy` of an array of `dtype` and `shape` and write its header; the
    /// caller writes its data (product of `shape` elements, C order) into the returned writer
    /// before the next entry is started.
    pub fn array(&mut self, name: &str, dtype: Dtype, shape: &[usize]) -> std::io::Result<&mut impl Write> {
        let header = header(dtype, shape);
        let data = shape
            .iter()
            .try_fold(dtype.size() as u64, |n, &d| n.checked_mul(d as u64));
        let bytes = data.and_then(|d| d.checked_add(header.len() as u64));
        let options = SimpleFileOptions::default()
            .compression_method(CompressionMethod::Stored)
            .large_file(bytes.is_none_or(|b| b >= u64::from(u32::MAX)));
        let zip = self.zip();
        zip.start_file(format!("{name}.npy"), options)?;
        zip.write_all(&header)?;
        Ok(zip)
    }

    /// The entry `NAME.npy` of a one-dimensional `<f8` array.
    pub fn f64s(&mut self, name: &str, values: &[f64]) -> std::io::Result<()> {
        let out = self.array(name, Dtype::F64, &[values.len()])?;
        values.iter().try_for_each(|v| out.write_all(&v.to_le_bytes()))
    }

    /// The entry `NAME.npy` of a 0-d `<f8` array holding `value` (`float(archive[NAME])`).
    pub fn f64(&mut self, name: &str, value: f64) -> std::io::Result<()> {
        self.array(name, Dtype::F64, &[])?.write_all(&value.to_le_bytes())
    }

    /// The entry `NAME.npy` of a 0-d `<UN` array holding `text` (N its code points, at least
    /// one: numpy's own for the empty string), so that `str(archive[NAME])` is `text`.
    pub fn text(&mut self, name: &str, text: &str) -> std::io::Result<()> {
        let n = text.chars().count().max(1);
        let out = self.array(name, Dtype::Unicode(n), &[])?;
        for c in text.chars() {
            out.write_all(&u32::from(c).to_le_bytes())?;
        }
        if text.is_empty() {
            out.write_all(&[0; 4])?;
        }
        Ok(())
    }

    /// Write the central directory; the writer back. An archive a write of which failed is an
    /// error here too, whether or not that error was passed on.
    pub fn finish(mut self) -> std::io::Result<W> {
        let inner = self.zip.take().expect("taken only here").finish()?;
        if self.abandoned.load(Ordering::Relaxed) {
            return Err(std::io::Error::other("an earlier write to the archive failed"));
        }
        Ok(inner.inner)
    }
}

impl<W: Write + Seek> Drop for Npz<W> {
    fn drop(&mut self) {
        // before the zip writer's own drop, which then writes into nothing
        self.abandoned.store(true, Ordering::Relaxed);
    }
}

/// The writer of an [`Npz`]: `W` until the archive is abandoned (dropped unfinished, or a write or
/// seek into `W` failed), then a sink that takes everything and touches nothing. It keeps the
/// position and the length written, so that the zip writer's seeks still add up in the sink.
struct Abandonable<W> {
    inner: W,
    abandoned: Arc<AtomicBool>,
    /// the position
    at: u64,
    /// the length written (`W` starts empty)
    end: u64,
}

impl<W> Abandonable<W> {
    /// `op` on the inner writer, unless abandoned (then `idle`); a failure abandons it.
    fn pass<T>(&mut self, idle: T, op: impl FnOnce(&mut W) -> std::io::Result<T>) -> std::io::Result<T> {
        if self.abandoned.load(Ordering::Relaxed) {
            return Ok(idle);
        }
        op(&mut self.inner).inspect_err(|_| self.abandoned.store(true, Ordering::Relaxed))
    }

    /// Move to `at`.
    fn moved(&mut self, at: u64) -> u64 {
        self.at = at;
        self.end = self.end.max(at);
        at
    }
}

impl<W: Write> Write for Abandonable<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.pass(buf.len(), |w| w.write(buf))?;
        self.moved(self.at + n as u64);
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.pass((), Write::flush)
    }
}

impl<W: Seek> Seek for Abandonable<W> {
    fn seek(&mut self, pos: SeekFrom) -> std::io::Result<u64> {
        let (base, offset) = match pos {
            SeekFrom::Start(at) => (at, 0),
            SeekFrom::Current(d) => (self.at, d),
            SeekFrom::End(d) => (self.end, d),
        };
        let at = self.pass(base.saturating_add_signed(offset), |w| w.seek(pos))?;
        Ok(self.moved(at))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The header numpy (2.4) writes for `np.save(f, np.zeros((2, 3), np.float32))`.
    #[test]
    fn headers_are_numpys_own() {
        let h = header(Dtype::F32, &[2, 3]);
        let dict = "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }";
        assert_eq!(h.len(), 128);
        assert_eq!(&h[..8], b"\x93NUMPY\x01\x00");
        assert_eq!(u16::from_le_bytes([h[8], h[9]]), 118);
        assert_eq!(&h[10..10 + dict.len()], dict.as_bytes());
        assert!(h[10 + dict.len()..127].iter().all(|&b| b == b' '));
        assert_eq!(h[127], b'\n');
        let text = |d, s: &[usize]| String::from_utf8(header(d, s)[10..].to_vec()).unwrap();
        assert!(text(Dtype::F64, &[5]).contains("'descr': '<f8'") && text(Dtype::F64, &[5]).contains("(5,)"));
        assert!(text(Dtype::Unicode(7), &[]).starts_with("{'descr': '<U7', 'fortran_order': False, 'shape': (), }"));
        for shape in [&[][..], &[1], &[10, 20, 30], &[usize::MAX, usize::MAX, usize::MAX]] {
            assert_eq!(header(Dtype::F32, shape).len() % ALIGN, 0, "{shape:?}");
        }
    }

    /// A writer that takes `room` bytes, then fails as a full disk does; what it was asked after.
    struct Full {
        room: usize,
        written: Vec<u8>,
        asked_after: usize,
    }

    impl Write for Full {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            if self.written.len() + buf.len() > self.room {
                self.asked_after += 1;
                return Err(std::io::Error::from(std::io::ErrorKind::StorageFull));
            }
            self.written.extend_from_slice(buf);
            Ok(buf.len())
        }

        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    impl Seek for Full {
        fn seek(&mut self, _: SeekFrom) -> std::io::Result<u64> {
            Ok(self.written.len() as u64)
        }
    }

    /// On a full disk the first failing write is the error; the archive, dropped, writes nothing
    /// more (the zip writer's drop would write the central directory and print its failure).
    #[test]
    fn an_archive_on_a_full_disk_fails_once_and_writes_nothing_more() {
        let full = std::rc::Rc::new(std::cell::RefCell::new(Full {
            room: 300,
            written: Vec::new(),
            asked_after: 0,
        }));
        struct Shared(std::rc::Rc<std::cell::RefCell<Full>>);
        impl Write for Shared {
            fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
                self.0.borrow_mut().write(buf)
            }
            fn flush(&mut self) -> std::io::Result<()> {
                Ok(())
            }
        }
        impl Seek for Shared {
            fn seek(&mut self, pos: SeekFrom) -> std::io::Result<u64> {
                self.0.borrow_mut().seek(pos)
            }
        }
        let mut archive = Npz::new(Shared(std::rc::Rc::clone(&full)));
        let err = archive.f64s("t", &[0.0; 100]).unwrap_err();
        assert_eq!(err.kind(), std::io::ErrorKind::StorageFull);
        drop(archive);
        assert_eq!(full.borrow().asked_after, 1);
        // a failure passed over is still one at the end
        let archive = Npz::new(std::io::Cursor::new(Vec::new()));
        archive.abandoned.store(true, Ordering::Relaxed);
        assert!(archive.finish().is_err());
    }

    #[test]
    fn element_sizes() {
        assert_eq!(
            [Dtype::F32.size(), Dtype::F64.size(), Dtype::Unicode(3).size()],
            [4, 8, 12]
        );
    }
}
