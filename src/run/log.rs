//! `--log DIR`: the message streams as CSV, one file a topic, plus the ground
//! truth at every physics step. Files are written under temporary names and
//! renamed when the run ends, so an interrupted run leaves none half-written.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::base::error::{Error, Result};
use crate::base::null_figures::in_words;
use crate::eval::ground_truth::GroundTruth;
use crate::msg::{Message, Twist};
use crate::run::observe::{RunObserver, RunView};
use crate::run::report::Report;

/// The streams and their CSV headers.
const STREAMS: [(&str, &str); 7] = [
    (
        "scan",
        "stamp,ranges (360 values, m, index i at i degrees CCW; 0 = no return)",
    ),
    ("odom", "stamp,x,y,yaw,linear,angular"),
    (
        "imu",
        "stamp,yaw,angular_x,angular_y,angular_z,accel_x,accel_y,accel_z",
    ),
    ("magnetic_field", "stamp,bx,by,bz"),
    (
        "joint_states",
        "stamp,left_position,right_position,left_velocity,right_velocity",
    ),
    ("truth", "time,x,y,yaw,linear,lateral,angular"),
    ("cmd_vel", "time,linear,angular"),
];

/// Open CSV files of one run (of a fleet's, the first robot's here and
/// each other robot's in the folder of its name).
pub struct Logger {
    dir: PathBuf,
    files: Vec<BufWriter<File>>,
    finished: bool,
    /// Whether `create` made the folder (an unfinished log takes it away).
    made_dir: bool,
    /// Lines written per stream (the header is line 1).
    lines: [u64; STREAMS.len()],
    /// The cells written empty because they were NaN or inf: rows of
    /// `null_cells.csv`.
    nulls: Vec<String>,
    /// Whether it is the run's own log (not a fleet robot's beside it).
    own: bool,
    /// In a fleet's run, the other robots' logs, each in the folder of its
    /// name (the first robot's streams are this log's).
    members: Vec<Logger>,
}

/// The file that lists the cells a log wrote empty, and its header.
const NULL_CELLS: (&str, &str) = ("null_cells.csv", "file,line,column,was");

fn partial(dir: &Path, name: &str) -> PathBuf {
    dir.join(format!("{name}.csv.partial"))
}

impl Logger {
    /// Creates `dir` (if needed) and the stream files in it.
    pub fn create(dir: &Path) -> Result<Logger> {
        let made_dir = !dir.exists();
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        let mut files = Vec::with_capacity(STREAMS.len());
        for (name, header) in STREAMS {
            let path = partial(dir, name);
            let mut w = BufWriter::new(File::create(&path).map_err(|e| Error::io(&path, e))?);
            writeln!(w, "{header}").map_err(|e| Error::io(&path, e))?;
            files.push(w);
        }
        Ok(Logger {
            dir: dir.to_path_buf(),
            files,
            finished: false,
            made_dir,
            lines: [1; STREAMS.len()],
            nulls: Vec::new(),
            own: true,
            members: Vec::new(),
        })
    }

    /// Writes one line; a NaN or inf cell is written empty and listed in
    /// `null_cells.csv`, so one bad value never costs the log.
    fn write(&mut self, stream: usize, line: std::fmt::Arguments) -> Result<()> {
        let name = STREAMS[stream].0;
        self.lines[stream] += 1;
        let text = line.to_string();
        let (line, blanked) = crate::base::error::blank_non_finite(&text);
        for (column, cell) in blanked {
            let was = cell.parse().map_or("?", in_words);
            let at = self.lines[stream];
            self.nulls.push(format!("{name}.csv,{at},{column},{was}"));
        }
        let path = self.dir.join(format!("{name}.csv"));
        writeln!(self.files[stream], "{line}").map_err(|e| Error::io(&path, e))
    }

    /// Logs one message.
    pub fn message(&mut self, m: &Message) -> Result<()> {
        match m {
            Message::Scan(s) => {
                let mut line = format!("{}", s.header.stamp.seconds());
                for r in &s.ranges {
                    line.push(',');
                    line.push_str(&r.to_string());
                }
                self.write(0, format_args!("{line}"))
            }
            Message::Odom(o) => {
                let p = o.pose.pose.to_pose2();
                let t = &o.twist.twist;
                self.write(
                    1,
                    format_args!(
                        "{},{},{},{},{},{}",
                        o.header.stamp.seconds(),
                        p.x,
                        p.y,
                        p.yaw,
                        t.linear.x,
                        t.angular.z
                    ),
                )
            }
            Message::Imu(i) => {
                let (w, a) = (&i.angular_velocity, &i.linear_acceleration);
                self.write(
                    2,
                    format_args!(
                        "{},{},{},{},{},{},{},{}",
                        i.header.stamp.seconds(),
                        i.orientation.yaw(),
                        w.x,
                        w.y,
                        w.z,
                        a.x,
                        a.y,
                        a.z
                    ),
                )
            }
            Message::Mag(b) => {
                let f = &b.magnetic_field;
                self.write(
                    3,
                    format_args!("{},{},{},{}", b.header.stamp.seconds(), f.x, f.y, f.z),
                )
            }
            Message::Joints(j) => self.write(
                4,
                format_args!(
                    "{},{},{},{},{}",
                    j.header.stamp.seconds(),
                    j.position[0],
                    j.position[1],
                    j.velocity[0],
                    j.velocity[1]
                ),
            ),
        }
    }

    /// Logs the ground truth at `time`.
    pub fn truth(&mut self, time: f64, t: &GroundTruth) -> Result<()> {
        let p = &t.pose;
        self.write(
            5,
            format_args!(
                "{time},{},{},{},{},{},{}",
                p.x, p.y, p.yaw, t.linear, t.lateral, t.angular
            ),
        )
    }

    /// Logs a velocity command sent at `time`.
    pub fn command(&mut self, time: f64, cmd: &Twist) -> Result<()> {
        self.write(6, format_args!("{time},{},{}", cmd.linear.x, cmd.angular.z))
    }

    /// Flushes every file and gives it its final name.
    pub fn finish(&mut self) -> Result<()> {
        for (i, (name, _)) in STREAMS.iter().enumerate() {
            let from = partial(&self.dir, name);
            self.files[i].flush().map_err(|e| Error::io(&from, e))?;
            let to = self.dir.join(format!("{name}.csv"));
            std::fs::rename(&from, &to).map_err(|e| Error::io(&to, e))?;
        }
        if !self.nulls.is_empty() {
            let (name, header) = NULL_CELLS;
            let text = format!("{header}\n{}\n", self.nulls.join("\n"));
            crate::base::error::write_atomic(&self.dir.join(name), text.as_bytes())?;
        }
        self.finished = true;
        Ok(())
    }
}

impl RunObserver for Logger {
    fn begin(&mut self, run: &RunView) -> Result<()> {
        if self.own
            && self.members.is_empty()
            && let Some((_, others)) = run.scenario.robots.split_first()
        {
            for r in others {
                let mut log = Logger::create(&self.dir.join(&r.name))?;
                log.own = false;
                self.members.push(log);
            }
        }
        Ok(())
    }

    fn command(&mut self, time: f64, cmd: &Twist) -> Result<()> {
        Logger::command(self, time, cmd)
    }

    fn step(&mut self, run: &RunView, messages: &[Message]) -> Result<()> {
        for m in messages {
            self.message(m)?;
        }
        match run.truth {
            Some(t) => self.truth(run.seconds(), &t),
            None => Ok(()),
        }
    }

    fn finish(&mut self, _run: &RunView, _report: &Report) -> Result<()> {
        Logger::finish(self)
    }

    fn member(&mut self, k: usize) -> Option<&mut dyn RunObserver> {
        let member = self.members.get_mut(k.checked_sub(1)?)?;
        Some(member)
    }
}

impl Drop for Logger {
    fn drop(&mut self) {
        if !self.finished {
            for (name, _) in STREAMS {
                let _ = std::fs::remove_file(partial(&self.dir, name));
            }
            if self.made_dir {
                // Only if empty: nothing but what this log wrote is removed.
                let _ = std::fs::remove_dir(&self.dir);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msg::{Header, MagneticField, Time, Vector3};

    fn nan_reading() -> Message {
        Message::Mag(MagneticField {
            header: Header::new(Time::from_nanos(0), "mag_link"),
            magnetic_field: Vector3::new(f64::NAN, 2e-5, f64::INFINITY),
            magnetic_field_covariance: [0.0; 9],
        })
    }

    #[test]
    fn an_unfinished_log_leaves_no_folder_it_made_and_keeps_one_it_found() {
        let base = std::env::temp_dir().join(format!("navtwin-log-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&base);
        let made = base.join("made");
        let mut log = Logger::create(&made).unwrap();
        log.message(&nan_reading()).unwrap();
        drop(log);
        assert!(!made.exists(), "the folder it made is gone");
        let found = base.join("found");
        std::fs::create_dir_all(&found).unwrap();
        let mut log = Logger::create(&found).unwrap();
        log.message(&nan_reading()).unwrap();
        drop(log);
        assert!(found.exists(), "a folder it found stays");
        assert_eq!(
            std::fs::read_dir(&found).unwrap().count(),
            0,
            "and holds nothing of it"
        );
        let _ = std::fs::remove_dir_all(&base);
    }

    #[test]
    fn a_nan_cell_is_written_empty_and_listed_so_the_log_is_kept() {
        let dir = std::env::temp_dir().join(format!("navtwin-log-nan-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let mut log = Logger::create(&dir).unwrap();
        log.message(&nan_reading()).unwrap();
        log.message(&nan_reading()).unwrap();
        log.finish().unwrap();
        let mag = std::fs::read_to_string(dir.join("magnetic_field.csv")).unwrap();
        let rows: Vec<&str> = mag.lines().skip(1).collect();
        assert_eq!(rows, ["0,,0.00002,", "0,,0.00002,"]);
        let nulls = std::fs::read_to_string(dir.join(NULL_CELLS.0)).unwrap();
        assert_eq!(
            nulls.lines().collect::<Vec<_>>(),
            [
                NULL_CELLS.1,
                "magnetic_field.csv,2,2,not a number",
                "magnetic_field.csv,2,4,infinite",
                "magnetic_field.csv,3,2,not a number",
                "magnetic_field.csv,3,4,infinite"
            ]
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
