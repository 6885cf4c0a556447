//! Serialized FMU states: self-contained bytes, versioned and checked on read.
//!
//! Layout (little endian): magic `HPFMUST\0`, format version (u32), model
//! name and instantiation token (strings), payload length (u64), payload,
//! FNV-1a 64 checksum of everything before it. A state from another model,
//! another build of the model description (token), another format version,
//! truncated or altered bytes is refused with a message saying which.

const MAGIC: &[u8; 8] = b"HPFMUST\0";
/// Bump when the payload layout changes.
pub const FORMAT_VERSION: u32 = 2;

/// FNV-1a, 64 bit: enough to catch truncation and corruption (not an adversary).
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

#[derive(Default)]
pub struct Writer {
    buf: Vec<u8>,
}

impl Writer {
    pub fn new() -> Self {
        Writer::default()
    }
    pub fn u8(&mut self, v: u8) {
        self.buf.push(v);
    }
    pub fn u32(&mut self, v: u32) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub fn u64(&mut self, v: u64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub fn i64(&mut self, v: i64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub fn f64(&mut self, v: f64) {
        self.buf.extend_from_slice(&v.to_bits().to_le_bytes());
    }
    pub fn bool(&mut self, v: bool) {
        self.u8(v as u8);
    }
    pub fn str(&mut self, s: &str) {
        self.u64(s.len() as u64);
        self.buf.extend_from_slice(s.as_bytes());
    }
    pub fn f64s(&mut self, v: &[f64]) {
        self.u64(v.len() as u64);
        for &x in v {
            self.f64(x);
        }
    }
    pub fn into_bytes(self) -> Vec<u8> {
        self.buf
    }
}

pub struct Reader<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    pub fn new(buf: &'a [u8]) -> Self {
        Reader { buf, pos: 0 }
    }
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        if self.buf.len() - self.pos < n {
            return Err(format!(
                "state truncated at byte {} (wanted {n} more of {})",
                self.pos,
                self.buf.len()
            ));
        }
        let s = &self.buf[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }
    pub fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }
    pub fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().unwrap()))
    }
    pub fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }
    pub fn i64(&mut self) -> Result<i64, String> {
        Ok(i64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }
    pub fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_bits(self.u64()?))
    }
    pub fn bool(&mut self) -> Result<bool, String> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(format!("bad boolean byte {b} at {}", self.pos - 1)),
        }
    }
    /// A length that must fit in what is left (each element at least `min_size` bytes).
    pub fn len(&mut self, min_size: usize) -> Result<usize, String> {
        let n = self.u64()?;
        let left = (self.buf.len() - self.pos) as u64;
        if n.saturating_mul(min_size.max(1) as u64) > left {
            return Err(format!("state claims {n} elements but only {left} bytes are left"));
        }
        Ok(n as usize)
    }
    pub fn str(&mut self) -> Result<String, String> {
        let n = self.len(1)?;
        String::from_utf8(self.take(n)?.to_vec()).map_err(|_| "state string is not UTF-8".to_string())
    }
    pub fn f64s(&mut self) -> Result<Vec<f64>, String> {
        let n = self.len(8)?;
        (0..n).map(|_| self.f64()).collect()
    }
    pub fn finish(&self) -> Result<(), String> {
        if self.pos == self.buf.len() {
            Ok(())
        } else {
            Err(format!("{} unexpected bytes after the state", self.buf.len() - self.pos))
        }
    }
}

/// Wraps a payload with the header and checksum.
pub fn seal(model: &str, token: &str, payload: &[u8]) -> Vec<u8> {
    let mut w = Writer::new();
    w.buf.extend_from_slice(MAGIC);
    w.u32(FORMAT_VERSION);
    w.str(model);
    w.str(token);
    w.u64(payload.len() as u64);
    w.buf.extend_from_slice(payload);
    let sum = fnv1a(&w.buf);
    w.u64(sum);
    w.into_bytes()
}

/// Checks the header and checksum and returns the payload.
pub fn open<'a>(bytes: &'a [u8], model: &str, token: &str) -> Result<&'a [u8], String> {
    if bytes.len() < MAGIC.len() + 4 + 8 || &bytes[..8] != MAGIC {
        return Err("not a hotpress FMU state (bad magic)".into());
    }
    let (body, sum) = bytes.split_at(bytes.len() - 8);
    if fnv1a(body) != u64::from_le_bytes(sum.try_into().unwrap()) {
        return Err("FMU state checksum mismatch (truncated or corrupted)".into());
    }
    let mut r = Reader::new(body);
    r.take(8)?;
    let v = r.u32()?;
    if v != FORMAT_VERSION {
        return Err(format!("FMU state format version {v}, this FMU reads version {FORMAT_VERSION}"));
    }
    let m = r.str()?;
    if m != model {
        return Err(format!("FMU state is of model '{m}', this instance is '{model}'"));
    }
    let t = r.str()?;
    if t != token {
        return Err(format!("FMU state was made by an FMU with token {t}, this one is {token}"));
    }
    let n = r.len(1)?;
    let payload = r.take(n)?;
    r.finish()?;
    Ok(payload)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sealed_state_round_trips_and_every_single_byte_flip_is_refused() {
        let mut w = Writer::new();
        w.f64(1.5);
        w.str("ss304");
        w.f64s(&[1.0, 2.0]);
        let payload = w.into_bytes();
        let bytes = seal("hotpress_chain", "{tok}", &payload);
        assert_eq!(open(&bytes, "hotpress_chain", "{tok}").unwrap(), payload.as_slice());
        for i in 0..bytes.len() {
            let mut b = bytes.clone();
            b[i] ^= 0x20;
            assert!(open(&b, "hotpress_chain", "{tok}").is_err(), "flip at {i} accepted");
        }
        for n in 0..bytes.len() {
            assert!(open(&bytes[..n], "hotpress_chain", "{tok}").is_err());
        }
        assert!(open(&bytes, "hotpress_rod", "{tok}").unwrap_err().contains("hotpress_rod"));
        assert!(open(&bytes, "hotpress_chain", "{other}").is_err());
    }

    #[test]
    fn reader_refuses_lengths_longer_than_the_data() {
        let mut w = Writer::new();
        w.u64(u64::MAX);
        let b = w.into_bytes();
        assert!(Reader::new(&b).f64s().is_err());
    }
}
