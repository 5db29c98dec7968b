//! Samples as CDR bytes: the twin's messages are encoded once by
//! [`crate::rosmsg`] (the bytes MCAP stores, with their encapsulation
//! header), so the DDS writers and readers carry bytes, not types.
//! RustDDS writes and reads the 4-byte encapsulation header itself.

use rustdds::RepresentationIdentifier;
use rustdds::bytes::Bytes;
use rustdds::no_key::{Decode, DefaultDecoder, DeserializerAdapter, SerializerAdapter};

/// XCDR1 little-endian encapsulation, as `rosmsg`'s encoder writes it.
const HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// One sample's CDR bytes, encapsulation header first.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RawCdr(pub Vec<u8>);

impl RawCdr {
    /// The bytes after the encapsulation header.
    pub fn body(&self) -> &[u8] {
        self.0.get(HEADER.len()..).unwrap_or_default()
    }

    /// A sample of `body`, with the little-endian header put in front.
    pub fn from_body(body: &[u8]) -> RawCdr {
        let mut bytes = Vec::with_capacity(HEADER.len() + body.len());
        bytes.extend_from_slice(&HEADER);
        bytes.extend_from_slice(body);
        RawCdr(bytes)
    }
}

/// The adapter RustDDS writes and reads [`RawCdr`] through.
pub struct RawAdapter;

/// What cannot go wrong in passing bytes through.
#[derive(Debug, thiserror::Error)]
#[error("a raw CDR sample")]
pub struct RawError;

impl SerializerAdapter<RawCdr> for RawAdapter {
    type Error = RawError;

    fn output_encoding() -> RepresentationIdentifier {
        RepresentationIdentifier::CDR_LE
    }

    fn to_bytes(value: &RawCdr) -> Result<Bytes, RawError> {
        Ok(Bytes::copy_from_slice(value.body()))
    }
}

impl DeserializerAdapter<RawCdr> for RawAdapter {
    type Error = RawError;
    type Decoded = RawCdr;

    fn supported_encodings() -> &'static [RepresentationIdentifier] {
        &[RepresentationIdentifier::CDR_LE]
    }

    fn transform_decoded(decoded: RawCdr) -> RawCdr {
        decoded
    }
}

impl DefaultDecoder<RawCdr> for RawAdapter {
    type Decoder = RawDecoder;
    const DECODER: RawDecoder = RawDecoder;
}

/// Copies a sample's body behind the header.
#[derive(Debug, Clone, Copy)]
pub struct RawDecoder;

impl Decode<'_, RawCdr> for RawDecoder {
    type Error = RawError;

    fn decode_bytes(
        self,
        input_bytes: &[u8],
        _encoding: RepresentationIdentifier,
    ) -> Result<RawCdr, RawError> {
        Ok(RawCdr::from_body(input_bytes))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_header_is_taken_off_and_put_back() {
        let sample = RawCdr(vec![0, 1, 0, 0, 7, 8, 9]);
        let bytes = RawAdapter::to_bytes(&sample).unwrap();
        assert_eq!(&bytes[..], &[7, 8, 9]);
        let back = RawDecoder
            .decode_bytes(&bytes, RepresentationIdentifier::CDR_LE)
            .unwrap();
        assert_eq!(back, sample);
        assert_eq!(RawCdr(vec![0, 1]).body(), &[] as &[u8]);
    }
}
