//! How a ROS 2 client ties a service reply to its request, which differs
//! between the RMWs (ros-interop.md §9):
//!
//! - rmw_cyclonedds_cpp writes its own 16-byte header before the request's
//!   fields — the client's 64-bit id, then the request's 64-bit sequence
//!   number (`cdds_request_header_t`) — and expects it back before the
//!   reply's fields;
//! - rmw_fastrtps_cpp sends the request plain, with the client's reply
//!   reader in the sample's related-sample-identity (inline QoS), and
//!   takes the reply whose related sample identity is the request's own
//!   sample identity (writer GUID and sequence number).
//!
//! So a request that carries a related sample identity is Fast DDS's, and
//! any other one has the Cyclone header.

use rustdds::SampleIdentity;

use crate::edges::dds::raw::RawCdr;

/// The bytes of rmw_cyclonedds' request header.
pub const CYCLONE_HEADER_LEN: usize = 16;

/// What a reply must carry to reach the client that asked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RequestIdentity {
    /// rmw_cyclonedds: the header to write back before the reply.
    Cyclone([u8; CYCLONE_HEADER_LEN]),
    /// rmw_fastrtps: the request's sample identity, sent back as the
    /// reply's related sample identity.
    FastRtps(SampleIdentity),
}

/// A request sample split into who asked and the request's own CDR;
/// `related` and `own` are the sample's related and own identities.
/// `None` when a Cyclone request is too short to hold its header.
pub fn split(
    sample: &RawCdr,
    related: Option<SampleIdentity>,
    own: SampleIdentity,
) -> Option<(RequestIdentity, RawCdr)> {
    if related.is_some() {
        return Some((RequestIdentity::FastRtps(own), sample.clone()));
    }
    let body = sample.body();
    let header: [u8; CYCLONE_HEADER_LEN] = body.get(..CYCLONE_HEADER_LEN)?.try_into().ok()?;
    Some((
        RequestIdentity::Cyclone(header),
        RawCdr::from_body(&body[CYCLONE_HEADER_LEN..]),
    ))
}

/// The reply sample for `identity`, and the related sample identity to
/// write it with (Fast DDS's).
pub fn reply(identity: RequestIdentity, response: &RawCdr) -> (RawCdr, Option<SampleIdentity>) {
    match identity {
        RequestIdentity::Cyclone(header) => {
            let mut body = header.to_vec();
            body.extend_from_slice(response.body());
            (RawCdr::from_body(&body), None)
        }
        RequestIdentity::FastRtps(own) => (response.clone(), Some(own)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rustdds::{GUID, SequenceNumber};

    fn identity(seq: i64) -> SampleIdentity {
        SampleIdentity {
            writer_guid: GUID::from_bytes([7; 16]),
            sequence_number: SequenceNumber::from(seq),
        }
    }

    #[test]
    fn a_cyclone_header_is_taken_off_the_request_and_put_on_the_reply() {
        let mut body = 42u64.to_le_bytes().to_vec();
        body.extend(3i64.to_le_bytes());
        body.extend([1, 0, 0, 0]);
        let (who, request) = split(&RawCdr::from_body(&body), None, identity(9)).unwrap();
        assert_eq!(request.body(), &[1, 0, 0, 0]);
        let (answer, related) = reply(who, &RawCdr::from_body(&[5, 6]));
        assert_eq!(related, None);
        assert_eq!(&answer.body()[..8], &42u64.to_le_bytes());
        assert_eq!(&answer.body()[8..16], &3i64.to_le_bytes());
        assert_eq!(&answer.body()[16..], &[5, 6]);
        assert_eq!(split(&RawCdr::from_body(&[1; 15]), None, identity(1)), None);
    }

    #[test]
    fn a_fast_dds_request_is_answered_on_its_own_sample_identity() {
        let request = RawCdr::from_body(&[1, 0, 0, 0]);
        let (who, plain) = split(&request, Some(identity(1)), identity(4)).unwrap();
        assert_eq!(plain, request);
        let (answer, related) = reply(who, &RawCdr::from_body(&[5]));
        assert_eq!((answer.body(), related), (&[5u8][..], Some(identity(4))));
    }
}
