//! The protobuf wire format, as far as ONNX files need it: varints, 32-bit floats, and
//! length-delimited fields (strings, bytes, packed arrays, nested messages). Reading never
//! panics: a truncated or malformed buffer is an error.

/// A field's value as the wire gives it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value<'a> {
    Varint(u64),
    Fixed64(u64),
    Bytes(&'a [u8]),
    Fixed32(u32),
}

/// Why bytes are not a protobuf message.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("not a protobuf message: {0}")]
pub struct WireError(pub String);

/// Reads the fields of one message in order.
pub struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    pub fn new(bytes: &'a [u8]) -> Self {
        Self { bytes, at: 0 }
    }

    fn varint(&mut self) -> Result<u64, WireError> {
        let mut value = 0u64;
        for shift in (0..64).step_by(7) {
            let byte = *self.bytes.get(self.at).ok_or_else(|| WireError("truncated varint".into()))?;
            self.at += 1;
            value |= u64::from(byte & 0x7f) << shift;
            if byte & 0x80 == 0 {
                return Ok(value);
            }
        }
        Err(WireError("a varint longer than 10 bytes".into()))
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8], WireError> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.bytes.len());
        let end = end.ok_or_else(|| WireError(format!("a field of {n} bytes runs past the end")))?;
        let out = &self.bytes[self.at..end];
        self.at = end;
        Ok(out)
    }

    /// The next field (number and value), or none at the end.
    pub fn next_field(&mut self) -> Result<Option<(u32, Value<'a>)>, WireError> {
        if self.at >= self.bytes.len() {
            return Ok(None);
        }
        let key = self.varint()?;
        let field = u32::try_from(key >> 3).map_err(|_| WireError("a field number past 2^32".into()))?;
        if field == 0 {
            return Err(WireError("field number 0".into()));
        }
        let value = match key & 7 {
            0 => Value::Varint(self.varint()?),
            1 => Value::Fixed64(u64::from_le_bytes(self.take(8)?.try_into().expect("8 bytes"))),
            2 => {
                let n =
                    usize::try_from(self.varint()?).map_err(|_| WireError("a length past usize".into()))?;
                Value::Bytes(self.take(n)?)
            }
            5 => Value::Fixed32(u32::from_le_bytes(self.take(4)?.try_into().expect("4 bytes"))),
            other => return Err(WireError(format!("wire type {other} (groups are not used by ONNX)"))),
        };
        Ok(Some((field, value)))
    }
}

/// A packed (or single) repeated varint field's values.
pub fn varints(value: Value<'_>) -> Result<Vec<u64>, WireError> {
    match value {
        Value::Varint(v) => Ok(vec![v]),
        Value::Bytes(b) => {
            let mut r = Reader::new(b);
            let mut out = Vec::new();
            while r.at < b.len() {
                out.push(r.varint()?);
            }
            Ok(out)
        }
        _ => Err(WireError("expected integers".into())),
    }
}

/// A packed (or single) repeated float field's values.
pub fn floats(value: Value<'_>) -> Result<Vec<f32>, WireError> {
    match value {
        Value::Fixed32(v) => Ok(vec![f32::from_bits(v)]),
        Value::Bytes(b) if b.len() % 4 == 0 => {
            Ok(b.chunks_exact(4).map(|c| f32::from_le_bytes(c.try_into().expect("4 bytes"))).collect())
        }
        _ => Err(WireError("expected 32-bit floats".into())),
    }
}

/// A string field's text.
pub fn text(value: Value<'_>) -> Result<String, WireError> {
    match value {
        Value::Bytes(b) => {
            String::from_utf8(b.to_vec()).map_err(|_| WireError("a string that is not UTF-8".into()))
        }
        _ => Err(WireError("expected a string".into())),
    }
}

/// A nested message's bytes.
pub fn message(value: Value<'_>) -> Result<&[u8], WireError> {
    match value {
        Value::Bytes(b) => Ok(b),
        _ => Err(WireError("expected a message".into())),
    }
}

/// Writes one message's fields.
#[derive(Default)]
pub struct Writer(pub Vec<u8>);

impl Writer {
    fn varint(&mut self, mut v: u64) {
        loop {
            let byte = (v & 0x7f) as u8;
            v >>= 7;
            if v == 0 {
                self.0.push(byte);
                return;
            }
            self.0.push(byte | 0x80);
        }
    }

    fn key(&mut self, field: u32, wire: u64) {
        self.varint((u64::from(field) << 3) | wire);
    }

    pub fn int(&mut self, field: u32, v: i64) -> &mut Self {
        self.key(field, 0);
        self.varint(v as u64);
        self
    }

    pub fn float(&mut self, field: u32, v: f32) -> &mut Self {
        self.key(field, 5);
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }

    pub fn bytes(&mut self, field: u32, b: &[u8]) -> &mut Self {
        self.key(field, 2);
        self.varint(b.len() as u64);
        self.0.extend_from_slice(b);
        self
    }

    pub fn text(&mut self, field: u32, s: &str) -> &mut Self {
        self.bytes(field, s.as_bytes())
    }

    pub fn packed_ints(&mut self, field: u32, values: &[i64]) -> &mut Self {
        let mut inner = Writer::default();
        for &v in values {
            inner.varint(v as u64);
        }
        self.bytes(field, &inner.0)
    }

    pub fn packed_floats(&mut self, field: u32, values: &[f32]) -> &mut Self {
        let b: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        self.bytes(field, &b)
    }
}
