//! Where a recording goes: an `.rrd` file, a viewer we spawn, a viewer
//! already running — any of them at once. Everything that can fail on the
//! user's input is checked before the run starts.

use std::net::{TcpStream, ToSocketAddrs};
use std::path::{Path, PathBuf};
use std::time::Duration;

use rerun::RecordingStream;
use rerun::external::re_uri::ProxyUri;
use rerun::sink::{FileSink, GrpcSink, LogSink};

use crate::base::error::{Error, Result, check_writable};

/// The viewer's default gRPC address (`rerun --connect` listens here).
pub const DEFAULT_URL: &str = "rerun+http://127.0.0.1:9876/proxy";

/// How to install the viewer, for error messages.
const INSTALL_HINT: &str = "install the viewer with `pip install rerun-sdk==0.36.*` or \
                            `cargo install rerun-cli --version 0.36.*`, or save with --rrd FILE";

/// The destinations a user asked for on the command line.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Destinations {
    /// Save the recording to this `.rrd` file.
    pub rrd: Option<PathBuf>,
    /// Start a viewer (the `rerun` executable on `PATH`) and stream to it.
    pub spawn: bool,
    /// Stream to a viewer at this gRPC URL.
    pub connect: Option<String>,
}

impl Destinations {
    /// Whether any destination was asked for (if not, nothing of Rerun runs).
    pub fn any(&self) -> bool {
        self.rrd.is_some() || self.spawn || self.connect.is_some()
    }

    /// Checks every destination before the run: the `.rrd` folder exists,
    /// `rerun` is on `PATH`, the URL is a viewer's proxy address.
    pub fn check(&self) -> Result<()> {
        if let Some(path) = &self.rrd {
            check_writable(path)?;
            if path.is_dir() {
                return Err(Error::Request(format!(
                    "--rrd {}: is a folder; give a file name such as run.rrd",
                    path.display()
                )));
            }
        }
        if self.spawn && find_on_path("rerun").is_none() {
            return Err(Error::Request(format!(
                "--spawn: no `rerun` viewer found on PATH; {INSTALL_HINT}"
            )));
        }
        if let Some(url) = &self.connect {
            check_listening(url, &proxy_uri(url)?)?;
        }
        Ok(())
    }

    /// Opens one recording stream, named `name`, sending to every
    /// destination; the `.rrd` is written under a temporary name until
    /// [`Destinations::finish`] renames it.
    pub fn open(&self, name: &str) -> Result<RecordingStream> {
        self.check()?;
        let mut sinks: Vec<Box<dyn LogSink>> = Vec::new();
        if let Some(path) = &self.rrd {
            let partial = partial_path(path);
            let sink = FileSink::new(&partial).map_err(|e| {
                Error::io(
                    &partial,
                    std::io::Error::other(format!("cannot write: {e}")),
                )
            })?;
            sinks.push(Box::new(sink));
        }
        if self.spawn {
            let info = rerun::spawn(&rerun::SpawnOptions::default())
                .map_err(|e| Error::Request(format!("--spawn: {e}; {INSTALL_HINT}")))?;
            let url = format!("rerun+http://127.0.0.1:{}/proxy", info.port);
            sinks.push(Box::new(GrpcSink::new(proxy_uri(&url)?)));
        }
        if let Some(url) = &self.connect {
            sinks.push(Box::new(GrpcSink::new(proxy_uri(url)?)));
        }
        rerun::RecordingStreamBuilder::new("navtwin")
            .recording_name(name)
            .set_sinks(sinks)
            .map_err(|e| Error::Request(format!("cannot start the recording: {e}")))
    }

    /// Flushes the stream and gives the `.rrd` its final name.
    pub fn finish(&self, stream: RecordingStream) -> Result<()> {
        if let Err(e) = stream.flush_with_timeout(FLUSH_TIMEOUT) {
            // Not dropped: Rerun's drop flushes its sinks again, without a
            // timeout, and a file sink whose writer died (a full disk) never
            // answers, so the drop would wait forever. The run ends with this
            // error; its threads end with the process.
            std::mem::forget(stream);
            // The file sink says only that its thread stopped; a write of our
            // own to the same file finds what the operating system said.
            let failed_file = self.rrd.as_ref().and_then(|path| {
                let partial = partial_path(path);
                let cause = write_probe(&partial);
                let _ = std::fs::remove_file(&partial);
                cause.map(|io| (path, io))
            });
            return Err(match failed_file {
                Some((path, io)) => Error::io(
                    path,
                    std::io::Error::new(
                        io.kind(),
                        format!("the recording could not be written: {io} ({e})"),
                    ),
                ),
                None => Error::Request(format!(
                    "the recording was not taken within {} s: {e}",
                    FLUSH_TIMEOUT.as_secs()
                )),
            });
        }
        drop(stream);
        if let Some(path) = &self.rrd {
            let partial = partial_path(path);
            std::fs::rename(&partial, path).map_err(|e| Error::io(path, e))?;
        }
        Ok(())
    }

    /// Removes the half-written `.rrd` of a run that failed.
    pub fn abandon(&self, stream: RecordingStream) {
        drop(stream);
        if let Some(path) = &self.rrd {
            let _ = std::fs::remove_file(partial_path(path));
        }
    }
}

/// How long the end of a run waits for the viewers to take the recording.
const FLUSH_TIMEOUT: Duration = Duration::from_secs(20);

/// How long `--connect` waits for the viewer to answer before the run.
const CONNECT_TIMEOUT: Duration = Duration::from_secs(2);

/// Fails unless something listens at the viewer's address (a stream to no
/// one would wait for it forever).
fn check_listening(url: &str, uri: &ProxyUri) -> Result<()> {
    let host = uri.origin.host.to_string();
    let port = uri.origin.port;
    let unreachable = |why: String| {
        Error::Request(format!(
            "--connect {url}: no viewer listening at {host}:{port} ({why}); start one with \
             `rerun`, or use --spawn or --rrd FILE"
        ))
    };
    let host_for_lookup = host.trim_start_matches('[').trim_end_matches(']');
    let addresses = (host_for_lookup, port)
        .to_socket_addrs()
        .map_err(|e| unreachable(e.to_string()))?;
    let mut last = String::from("no address");
    for address in addresses {
        match TcpStream::connect_timeout(&address, CONNECT_TIMEOUT) {
            Ok(_) => return Ok(()),
            Err(e) => last = e.to_string(),
        }
    }
    Err(unreachable(last))
}

/// The error a write to `path` gives now, if any: appends a block and
/// syncs it (the file is about to be removed either way).
fn write_probe(path: &Path) -> Option<std::io::Error> {
    use std::io::Write;
    let mut file = match std::fs::OpenOptions::new().append(true).open(path) {
        Ok(f) => f,
        Err(e) => return Some(e),
    };
    file.write_all(&[0; 64 * 1024])
        .and_then(|()| file.sync_all())
        .err()
}

/// The name an `.rrd` is written under while the run goes.
fn partial_path(path: &Path) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".partial");
    path.with_file_name(name)
}

/// Parses a viewer address such as [`DEFAULT_URL`].
fn proxy_uri(url: &str) -> Result<ProxyUri> {
    match url.parse::<rerun::external::re_uri::RedapUri>() {
        Ok(rerun::external::re_uri::RedapUri::Proxy(uri)) => Ok(uri),
        Ok(_) => Err(Error::Request(format!(
            "--connect {url}: not a viewer's proxy address (expected e.g. {DEFAULT_URL})"
        ))),
        Err(e) => Err(Error::Request(format!(
            "--connect {url}: {e} (expected e.g. {DEFAULT_URL})"
        ))),
    }
}

/// The first executable called `name` in the folders of `PATH`.
fn find_on_path(name: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|dir| dir.join(name))
        .find(|candidate| is_executable(candidate))
}

#[cfg(unix)]
fn is_executable(path: &Path) -> bool {
    use std::os::unix::fs::PermissionsExt;
    path.metadata()
        .is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
}

#[cfg(not(unix))]
fn is_executable(path: &Path) -> bool {
    path.is_file() || path.with_extension("exe").is_file()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_address_parses_and_junk_does_not() {
        assert!(proxy_uri(DEFAULT_URL).is_ok());
        let err = proxy_uri("not a url").unwrap_err().to_string();
        assert!(err.contains("--connect not a url"), "{err}");
    }

    #[test]
    fn the_partial_name_sits_beside_the_file() {
        assert_eq!(
            partial_path(Path::new("out/run.rrd")),
            PathBuf::from("out/run.rrd.partial")
        );
    }
}
