//! What the fuzz targets (`fuzz_targets/`) share: a private scratch folder that must be
//! empty again after every input ([`scratch`]), the readers' exercises ([`readers`]),
//! and the FMI call sequences of the `fmi_*` targets ([`calls`]).
//!
//! The properties every target holds, beyond "no crash" (AddressSanitizer, libFuzzer's
//! own leak, timeout and memory limits) and "no panic" (a panic aborts the input):
//! every error a reader returns has a message and, when it names a position, one inside
//! the text; nothing is left in the temporary folder; every FMI call answers with a
//! status of its standard, and an error status comes with a logged message.

pub mod calls;
pub mod readers;
pub mod scratch;

/// Reads the fuzzer's bytes as a sequence of small decisions; past the end every read
/// gives zeros, so any input is a complete program.
pub struct Bytes<'a> {
    data: &'a [u8],
}

impl<'a> Bytes<'a> {
    pub fn new(data: &'a [u8]) -> Bytes<'a> {
        Bytes { data }
    }

    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    pub fn u8(&mut self) -> u8 {
        match self.data.split_first() {
            Some((&b, rest)) => {
                self.data = rest;
                b
            }
            None => 0,
        }
    }

    pub fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
    }

    pub fn bool(&mut self) -> bool {
        self.u8() & 1 == 1
    }

    /// A float that is often one a model cares about (0, ±1, a step size, a huge value,
    /// NaN, an infinity) and otherwise any bit pattern.
    pub fn f64(&mut self) -> f64 {
        const NOTABLE: [f64; 12] = [
            0.0,
            1.0,
            -1.0,
            0.01,
            0.001,
            1e-300,
            1e300,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            -0.0,
            f64::MAX,
        ];
        let pick = self.u8();
        match NOTABLE.get(pick as usize % 16) {
            Some(&x) => x,
            None => f64::from_bits(u64::from(self.u32()) << 32 | u64::from(self.u32())),
        }
    }

    /// Up to `max` bytes as text (lossy), the length read first.
    pub fn text(&mut self, max: usize) -> String {
        let n = (self.u8() as usize).min(max).min(self.data.len());
        let (head, rest) = self.data.split_at(n);
        self.data = rest;
        String::from_utf8_lossy(head).into_owned()
    }

    /// The rest of the bytes.
    pub fn rest(&mut self) -> &'a [u8] {
        std::mem::take(&mut self.data)
    }
}
