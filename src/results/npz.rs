//! NumPy's `.npz`: a zip archive (stored, not compressed) of `.npy`
//! arrays, as `numpy.savez` writes it and `numpy.load` reads it. Written by
//! hand: little-endian f64, f32 and u8 arrays in the .npy 1.0 format.

/// An array's element type and its bytes (little-endian).
enum Data {
    F64(Vec<f64>),
    F32(Vec<f32>),
    U8(Vec<u8>),
}

/// An archive being assembled: arrays by name, in insertion order.
#[derive(Default)]
pub struct Npz {
    arrays: Vec<(String, Vec<usize>, Data)>,
}

impl Npz {
    pub fn f64(&mut self, name: &str, shape: &[usize], data: Vec<f64>) {
        self.push(name, shape, Data::F64(data));
    }

    pub fn f32(&mut self, name: &str, shape: &[usize], data: Vec<f32>) {
        self.push(name, shape, Data::F32(data));
    }

    /// Bytes (a UTF-8 text such as JSON, read back with
    /// `bytes(a).decode()`).
    pub fn bytes(&mut self, name: &str, data: Vec<u8>) {
        let n = data.len();
        self.push(name, &[n], Data::U8(data));
    }

    fn push(&mut self, name: &str, shape: &[usize], data: Data) {
        let n = match &data {
            Data::F64(v) => v.len(),
            Data::F32(v) => v.len(),
            Data::U8(v) => v.len(),
        };
        assert_eq!(
            shape.iter().product::<usize>(),
            n,
            "{name}: shape {shape:?}"
        );
        assert!(self.arrays.iter().all(|(a, ..)| a != name), "{name} twice");
        self.arrays.push((name.to_string(), shape.to_vec(), data));
    }

    /// The archive's bytes.
    pub fn finish(&self) -> Vec<u8> {
        let mut out = Vec::new();
        let mut central = Vec::new();
        for (name, shape, data) in &self.arrays {
            let file = format!("{name}.npy");
            let body = npy(shape, data);
            let crc = crc32(&body);
            let offset = out.len() as u32;
            // What the local header and the central directory both say:
            // version 2.0 needed, no flags, stored, 1980-01-01 00:00, the
            // checksum, both sizes, the name's length.
            let mut common = Vec::new();
            for v in [20u16, 0, 0, 0, 0x21] {
                common.extend(v.to_le_bytes());
            }
            common.extend(crc.to_le_bytes());
            common.extend((body.len() as u32).to_le_bytes());
            common.extend((body.len() as u32).to_le_bytes());
            common.extend((file.len() as u16).to_le_bytes());
            // The local file header (no extra field), then the data.
            out.extend(0x0403_4b50u32.to_le_bytes());
            out.extend(&common);
            out.extend(0u16.to_le_bytes());
            out.extend(file.as_bytes());
            out.extend(&body);
            // Its central directory entry: made by version 2.0.
            central.extend(0x0201_4b50u32.to_le_bytes());
            central.extend(20u16.to_le_bytes());
            central.extend(&common);
            central.extend([0u8; 12]); // extra, comment, disk, attributes
            central.extend(offset.to_le_bytes());
            central.extend(file.as_bytes());
        }
        let (start, size) = (out.len() as u32, central.len() as u32);
        out.extend(central);
        let n = self.arrays.len() as u16;
        out.extend(0x0605_4b50u32.to_le_bytes());
        out.extend([0u8; 4]); // this disk, the directory's disk
        out.extend(n.to_le_bytes());
        out.extend(n.to_le_bytes());
        out.extend(size.to_le_bytes());
        out.extend(start.to_le_bytes());
        out.extend(0u16.to_le_bytes());
        out
    }
}

/// One array in the .npy 1.0 format: magic, version, header (a Python
/// dict literal padded with spaces to a multiple of 64 bytes, ending in a
/// newline), then the data.
fn npy(shape: &[usize], data: &Data) -> Vec<u8> {
    let descr = match data {
        Data::F64(_) => "<f8",
        Data::F32(_) => "<f4",
        Data::U8(_) => "|u1",
    };
    let dims = match shape {
        [] => String::new(),
        [n] => format!("{n},"),
        _ => shape
            .iter()
            .map(|d| d.to_string())
            .collect::<Vec<_>>()
            .join(", "),
    };
    let mut header = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': ({dims}), }}");
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend((header.len() as u16).to_le_bytes());
    out.extend(header.as_bytes());
    match data {
        Data::F64(v) => v.iter().for_each(|x| out.extend(x.to_le_bytes())),
        Data::F32(v) => v.iter().for_each(|x| out.extend(x.to_le_bytes())),
        Data::U8(v) => out.extend(v),
    }
    out
}

/// CRC-32 (IEEE 802.3, reflected, as zip uses it).
fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= b as u32;
        for _ in 0..8 {
            crc = (crc >> 1) ^ (0xEDB8_8320 & (crc & 1).wrapping_neg());
        }
    }
    !crc
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc32_and_npy_headers_are_the_standards() {
        // The check value of CRC-32/ISO-HDLC.
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
        let a = npy(&[2, 3], &Data::F32(vec![0.0; 6]));
        assert_eq!(&a[..8], b"\x93NUMPY\x01\x00");
        let len = u16::from_le_bytes([a[8], a[9]]) as usize;
        assert_eq!((10 + len) % 64, 0);
        let header = std::str::from_utf8(&a[10..10 + len]).unwrap();
        assert!(header.starts_with("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }"));
        assert_eq!(a.len(), 10 + len + 24);
        let s = npy(&[], &Data::F64(vec![1.5]));
        let len = u16::from_le_bytes([s[8], s[9]]) as usize;
        let header = std::str::from_utf8(&s[10..10 + len]).unwrap();
        assert!(header.contains("'shape': (), "), "{header}");
        assert_eq!(&s[10 + len..], 1.5f64.to_le_bytes());
    }
}
