//! Which DDS domain and network the twin joins, from the variables ROS 2
//! reads (ROS_DOMAIN_ID; Humble's ROS_LOCALHOST_ONLY; Jazzy's
//! ROS_AUTOMATIC_DISCOVERY_RANGE and ROS_STATIC_PEERS) and navtwin's own
//! flags. Loopback is navtwin's default, as for rosbridge: the network
//! only when `--bind` names one.

use std::net::IpAddr;

use crate::edges::dds::graph::GidLayout;

/// The highest domain whose discovery port (7400 + 250·domain) fits UDP.
pub const MAX_DOMAIN: u16 = 232;

/// Where discovery and data go.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reach {
    /// The loopback interface only: this machine.
    Localhost,
    /// The interface of this address only.
    Interface(IpAddr),
    /// Every interface (`--bind 0.0.0.0`).
    Everywhere,
}

/// How the twin joins a ROS 2 graph.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DdsConfig {
    /// The DDS domain (ROS_DOMAIN_ID).
    pub domain: u16,
    /// Where it is seen.
    pub reach: Reach,
    /// The GID width of `ros_discovery_info` (the ROS 2 distribution).
    pub gids: GidLayout,
    /// What was set but is not followed, to be said to the user.
    pub warnings: Vec<String>,
}

impl DdsConfig {
    /// The configuration from `--domain`, `--bind` and `--ros2-distro`
    /// and the environment as `var` reads it.
    pub fn resolve(
        domain: Option<u16>,
        bind: IpAddr,
        gids: GidLayout,
        var: impl Fn(&str) -> Option<String>,
    ) -> Result<DdsConfig, String> {
        let domain = match domain {
            Some(d) => d,
            None => match var("ROS_DOMAIN_ID").filter(|v| !v.trim().is_empty()) {
                None => 0,
                Some(v) => v.trim().parse::<u16>().map_err(|_| {
                    format!("ROS_DOMAIN_ID={v}: a domain id from 0 to {MAX_DOMAIN}")
                })?,
            },
        };
        if domain > MAX_DOMAIN {
            return Err(format!(
                "domain {domain}: a ROS 2 domain id is 0 to {MAX_DOMAIN} (its discovery port must fit UDP)"
            ));
        }
        let mut warnings = Vec::new();
        let mut local = bind.is_loopback();
        if var("ROS_LOCALHOST_ONLY").as_deref().map(str::trim) == Some("1") {
            local = true;
        }
        if let Some(range) = var("ROS_AUTOMATIC_DISCOVERY_RANGE") {
            match range.trim() {
                "LOCALHOST" => local = true,
                "SUBNET" | "SYSTEM_DEFAULT" | "" => {}
                "OFF" => {
                    return Err(
                        "ROS_AUTOMATIC_DISCOVERY_RANGE=OFF: navtwin's DDS discovers \
                                automatically only (unset it, or LOCALHOST)"
                            .into(),
                    );
                }
                other => {
                    return Err(format!(
                        "ROS_AUTOMATIC_DISCOVERY_RANGE={other}: LOCALHOST, SUBNET, OFF or SYSTEM_DEFAULT"
                    ));
                }
            }
        }
        if var("ROS_STATIC_PEERS").is_some_and(|p| !p.trim().is_empty()) {
            warnings.push(
                "ROS_STATIC_PEERS is not followed: navtwin's DDS (RustDDS) discovers by multicast only"
                    .into(),
            );
        }
        if local && !bind.is_loopback() {
            warnings.push(format!(
                "DDS stays on this machine (the ROS 2 localhost setting) though --bind is {bind}"
            ));
        }
        let reach = if local {
            Reach::Localhost
        } else if bind.is_unspecified() {
            Reach::Everywhere
        } else {
            Reach::Interface(bind)
        };
        Ok(DdsConfig {
            domain,
            reach,
            gids,
            warnings,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env<'a>(vars: &'a [(&str, &str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |name| {
            vars.iter()
                .find(|(k, _)| *k == name)
                .map(|(_, v)| v.to_string())
        }
    }

    const LOOPBACK: IpAddr = IpAddr::V4(std::net::Ipv4Addr::LOCALHOST);
    const ANY: IpAddr = IpAddr::V4(std::net::Ipv4Addr::UNSPECIFIED);

    #[test]
    fn the_domain_comes_from_the_flag_then_ros_domain_id() {
        let h = GidLayout::Humble;
        let c = DdsConfig::resolve(None, LOOPBACK, h, env(&[("ROS_DOMAIN_ID", "7")])).unwrap();
        assert_eq!((c.domain, c.reach), (7, Reach::Localhost));
        let c = DdsConfig::resolve(Some(3), LOOPBACK, h, env(&[("ROS_DOMAIN_ID", "7")])).unwrap();
        assert_eq!(c.domain, 3);
        assert_eq!(
            DdsConfig::resolve(None, LOOPBACK, h, env(&[]))
                .unwrap()
                .domain,
            0
        );
        let bad = DdsConfig::resolve(None, LOOPBACK, h, env(&[("ROS_DOMAIN_ID", "x")]));
        assert!(bad.unwrap_err().contains("ROS_DOMAIN_ID=x"));
        assert!(DdsConfig::resolve(Some(233), LOOPBACK, h, env(&[])).is_err());
    }

    #[test]
    fn localhost_settings_win_over_an_open_bind() {
        let h = GidLayout::Humble;
        let open = DdsConfig::resolve(None, ANY, h, env(&[])).unwrap();
        assert_eq!(open.reach, Reach::Everywhere);
        for vars in [
            [("ROS_LOCALHOST_ONLY", "1")],
            [("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")],
        ] {
            let c = DdsConfig::resolve(None, ANY, h, env(&vars)).unwrap();
            assert_eq!(c.reach, Reach::Localhost);
            assert_eq!(c.warnings.len(), 1);
        }
        let off = DdsConfig::resolve(
            None,
            LOOPBACK,
            h,
            env(&[("ROS_AUTOMATIC_DISCOVERY_RANGE", "OFF")]),
        );
        assert!(off.unwrap_err().contains("OFF"));
        let peers = DdsConfig::resolve(None, LOOPBACK, h, env(&[("ROS_STATIC_PEERS", "10.0.0.2")]))
            .unwrap();
        assert!(peers.warnings[0].contains("ROS_STATIC_PEERS"));
    }
}
