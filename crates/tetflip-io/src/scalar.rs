//! Binary numbers of the point formats (PLY, PCD, NumPy): a type tag, its size,
//! and a bounds-checked read of one value as `f64`.

/// One binary number type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scalar {
    /// Signed 8-bit integer.
    I8,
    /// Unsigned 8-bit integer.
    U8,
    /// Signed 16-bit integer.
    I16,
    /// Unsigned 16-bit integer.
    U16,
    /// Signed 32-bit integer.
    I32,
    /// Unsigned 32-bit integer.
    U32,
    /// Signed 64-bit integer (read as the nearest `f64`).
    I64,
    /// Unsigned 64-bit integer (read as the nearest `f64`).
    U64,
    /// IEEE single precision.
    F32,
    /// IEEE double precision.
    F64,
}

impl Scalar {
    /// Size in bytes.
    pub fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::I64 | Scalar::U64 | Scalar::F64 => 8,
        }
    }

    /// Whether the type is a floating-point one (and so may hold NaN or infinity).
    pub fn is_float(self) -> bool {
        matches!(self, Scalar::F32 | Scalar::F64)
    }

    /// The value at `bytes[at..at + size]`, little- or big-endian; `None` when the
    /// slice is too short.
    pub fn read(self, bytes: &[u8], at: usize, little: bool) -> Option<f64> {
        let b = bytes.get(at..at.checked_add(self.size())?)?;
        macro_rules! num {
            ($t:ty) => {{
                let a = b.try_into().ok()?;
                if little {
                    <$t>::from_le_bytes(a)
                } else {
                    <$t>::from_be_bytes(a)
                }
            }};
        }
        Some(match self {
            Scalar::I8 => f64::from(b[0] as i8),
            Scalar::U8 => f64::from(b[0]),
            Scalar::I16 => f64::from(num!(i16)),
            Scalar::U16 => f64::from(num!(u16)),
            Scalar::I32 => f64::from(num!(i32)),
            Scalar::U32 => f64::from(num!(u32)),
            Scalar::I64 => num!(i64) as f64,
            Scalar::U64 => num!(u64) as f64,
            Scalar::F32 => f64::from(num!(f32)),
            Scalar::F64 => num!(f64),
        })
    }

    /// The value as the bits of an unsigned integer of the type's size (for packed
    /// colours); `None` when the slice is too short.
    pub fn read_bits(self, bytes: &[u8], at: usize, little: bool) -> Option<u64> {
        let b = bytes.get(at..at.checked_add(self.size())?)?;
        let mut v = 0u64;
        for k in 0..b.len() {
            let byte = if little { b[b.len() - 1 - k] } else { b[k] };
            v = (v << 8) | u64::from(byte);
        }
        Some(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_each_type_in_both_orders() {
        assert_eq!(Scalar::I8.read(&[0xff], 0, true), Some(-1.0));
        assert_eq!(Scalar::U8.read(&[0xff], 0, false), Some(255.0));
        assert_eq!(Scalar::I16.read(&[0xfe, 0xff], 0, true), Some(-2.0));
        assert_eq!(Scalar::U16.read(&[0x01, 0x02], 0, false), Some(258.0));
        assert_eq!(Scalar::I32.read(&(-7i32).to_be_bytes(), 0, false), Some(-7.0));
        assert_eq!(Scalar::U32.read(&7u32.to_le_bytes(), 0, true), Some(7.0));
        assert_eq!(
            Scalar::F32.read(&0.1f32.to_le_bytes(), 0, true),
            Some(f64::from(0.1f32))
        );
        assert_eq!(Scalar::F64.read(&0.1f64.to_be_bytes(), 0, false), Some(0.1));
        let mut b = vec![9u8];
        b.extend_from_slice(&(-3i64).to_le_bytes());
        assert_eq!(Scalar::I64.read(&b, 1, true), Some(-3.0));
        assert_eq!(Scalar::U64.read(&b, 2, true), None);
        assert_eq!(Scalar::F64.read(&b, usize::MAX, true), None);
        assert_eq!(
            Scalar::U32.read_bits(&0x00ff8040u32.to_le_bytes(), 0, true),
            Some(0x00ff8040)
        );
    }
}
