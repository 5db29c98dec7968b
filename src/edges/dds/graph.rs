//! The graph as `ros2 node list`, `ros2 topic info -v` and rqt_graph see
//! it: DDS has no nodes, so each ROS 2 context publishes
//! `rmw_dds_common/msg/ParticipantEntitiesInfo` on `ros_discovery_info`,
//! naming its nodes and the readers and writers of each (ros-interop.md
//! §9). The twin names the nodes of a real TurtleBot3 bringup.

use crate::edges::dds::raw::RawCdr;

/// The DDS topic of the graph's node table.
pub const TOPIC: &str = "ros_discovery_info";
/// Its DDS type.
pub const TYPE: &str = "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_";

/// How wide a `rmw_dds_common/msg/Gid` is: Humble's `char[24] data`
/// (RMW_GID_STORAGE_SIZE 24), Jazzy's `uint8[16] data`. An entity's GID
/// is its 16-byte DDS GUID, zero-padded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GidLayout {
    /// ROS 2 Humble: 24 bytes.
    #[default]
    Humble,
    /// ROS 2 Jazzy and later: 16 bytes.
    Jazzy,
}

impl GidLayout {
    /// The distribution a `--ros2-distro` names.
    pub fn parse(name: &str) -> Option<GidLayout> {
        match name {
            "humble" => Some(GidLayout::Humble),
            "jazzy" | "kilted" | "rolling" => Some(GidLayout::Jazzy),
            _ => None,
        }
    }

    fn width(self) -> usize {
        match self {
            GidLayout::Humble => 24,
            GidLayout::Jazzy => 16,
        }
    }
}

/// One node and its endpoints' GUIDs.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NodeEntities {
    /// `/` or `/tb3_0`.
    pub namespace: String,
    /// `turtlebot3_node`.
    pub name: String,
    /// Its readers (subscriptions, service request readers).
    pub readers: Vec<[u8; 16]>,
    /// Its writers (publishers, service reply writers).
    pub writers: Vec<[u8; 16]>,
}

/// The CDR of a participant's `ParticipantEntitiesInfo`.
pub fn participant_info(
    layout: GidLayout,
    participant: [u8; 16],
    nodes: &[NodeEntities],
) -> RawCdr {
    let mut w = Body::default();
    w.gid(layout, &participant);
    w.u32(nodes.len() as u32);
    for node in nodes {
        w.string(&node.namespace);
        w.string(&node.name);
        for list in [&node.readers, &node.writers] {
            w.u32(list.len() as u32);
            for guid in list {
                w.gid(layout, guid);
            }
        }
    }
    RawCdr::from_body(&w.0)
}

/// CDR body bytes, aligned from their start.
#[derive(Default)]
struct Body(Vec<u8>);

impl Body {
    fn u32(&mut self, v: u32) {
        while !self.0.len().is_multiple_of(4) {
            self.0.push(0);
        }
        self.0.extend_from_slice(&v.to_le_bytes());
    }

    fn string(&mut self, s: &str) {
        self.u32(s.len() as u32 + 1);
        self.0.extend_from_slice(s.as_bytes());
        self.0.push(0);
    }

    fn gid(&mut self, layout: GidLayout, guid: &[u8; 16]) {
        self.0.extend_from_slice(guid);
        self.0.resize(self.0.len() + layout.width() - guid.len(), 0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_node_table_is_laid_out_as_rmw_dds_common_reads_it() {
        let node = NodeEntities {
            namespace: "/".into(),
            name: "amcl".into(),
            readers: vec![[1; 16]],
            writers: vec![[2; 16], [3; 16]],
        };
        let humble = participant_info(GidLayout::Humble, [9; 16], std::slice::from_ref(&node));
        let b = humble.body();
        assert_eq!(&b[..16], &[9; 16]);
        assert_eq!(&b[16..24], &[0; 8]);
        assert_eq!(&b[24..28], &1u32.to_le_bytes());
        // "/" (2 bytes with its NUL), padded to 4, then "amcl".
        assert_eq!(&b[28..34], &[2, 0, 0, 0, b'/', 0]);
        assert_eq!(&b[36..45], &[5, 0, 0, 0, b'a', b'm', b'c', b'l', 0]);
        // 3 bytes of padding, one reader, then two writers.
        assert_eq!(&b[48..52], &1u32.to_le_bytes());
        assert_eq!(&b[52..68], &[1; 16]);
        assert_eq!(&b[76..80], &2u32.to_le_bytes());
        assert_eq!(b.len(), 80 + 2 * 24);
        let jazzy = participant_info(GidLayout::Jazzy, [9; 16], &[node]);
        assert_eq!(jazzy.body().len(), 16 + 4 + 8 + 12 + 4 + 16 + 4 + 32);
    }
}
