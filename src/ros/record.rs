//! MCAP recordings in rosbag2's layout: profile `ros2`, schema `pkg/msg/Type` encoded
//! `ros2msg` with its dependencies, messages `cdr`, channel metadata `offered_qos_profiles`,
//! chunked and zstd-compressed, summary and indexes at the end. A recording cut short (a crash,
//! SIGKILL) keeps every completed chunk readable: chunks are written as they fill.

use super::msg::to_cdr;
use super::schema::ros2msg;
use mcap::records::MessageHeader;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

/// A topic's QoS as rosbag2 writes it (`offered_qos_profiles`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Qos {
    pub reliable: bool,
    pub transient_local: bool,
    pub depth: u32,
}

impl Qos {
    const fn new(reliable: bool, transient_local: bool, depth: u32) -> Qos {
        Qos {
            reliable,
            transient_local,
            depth,
        }
    }
    /// ROS 2's default: reliable, volatile, keep last 10.
    pub const DEFAULT: Qos = Qos::new(true, false, 10);
    pub const TF: Qos = Qos::new(true, false, 100);
    pub const TF_STATIC: Qos = Qos::new(true, true, 1);
    pub const CLOCK: Qos = Qos::new(false, false, 1);

    /// rosbag2's YAML (enum values as rmw's: reliability 1 reliable / 2 best effort,
    /// durability 1 transient local / 2 volatile, history 1 keep last).
    pub fn yaml(&self) -> String {
        let inf = "\n    sec: 2147483647\n    nsec: 4294967295";
        format!(
            "- history: 1\n  depth: {}\n  reliability: {}\n  durability: {}\n  deadline:{inf}\n  \
             lifespan:{inf}\n  liveliness: 1\n  liveliness_lease_duration:{inf}\n  \
             avoid_ros_namespace_conventions: false",
            self.depth,
            if self.reliable { 1 } else { 2 },
            if self.transient_local { 1 } else { 2 }
        )
    }
}

/// A write failure of the recording at `path`.
fn io_error(path: &str, e: impl std::fmt::Display) -> RecordError {
    RecordError::Io {
        path: path.to_string(),
        msg: e.to_string(),
    }
}

#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("{path}: cannot write the recording: {msg}")]
    Io { path: String, msg: String },
    #[error("no MCAP schema for message type '{0}'")]
    UnknownType(String),
    #[error("{path}: topic '{topic}': {msg}")]
    Message {
        path: String,
        topic: String,
        msg: String,
    },
}

pub struct Recorder {
    writer: mcap::Writer<BufWriter<File>>,
    path: String,
    /// Per channel: its topic and the next sequence number.
    channels: Vec<(String, u32)>,
    schemas: BTreeMap<String, u16>,
    buf: Vec<u8>,
}

/// A channel of a [`Recorder`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Channel(usize, u16);

impl Recorder {
    pub fn create(path: &Path) -> Result<Recorder, RecordError> {
        let p = path.display().to_string();
        let io = |e: &dyn std::fmt::Display| io_error(&p, e);
        let file = File::create(path).map_err(|e| io(&e))?;
        let mut writer = mcap::WriteOptions::new()
            .profile("ros2")
            .library(concat!("soft_skin ", env!("CARGO_PKG_VERSION")))
            // zstd's fastest level, compressed on the writing thread (no worker pool: on two
            // cores it competed with physics). Measured by `bench outputs` on the Panda: level
            // 1 single-threaded cost 87 µs per physics step of CPU in all, level 3 with two
            // workers 132 µs, for a file 2 % smaller; lz4 83 µs but a file 49 % bigger.
            .compression(Some(mcap::Compression::Zstd))
            .compression_level(1)
            .compression_threads(0)
            // Small chunks: a recording cut short loses at most one chunk (~0.25 MiB).
            .chunk_size(Some(256 * 1024))
            .create(BufWriter::new(file))
            .map_err(|e| io(&e))?;
        let mut meta = BTreeMap::new();
        meta.insert(
            "serialized_metadata".to_string(),
            "rosbag2_bagfile_information:\n  version: 8\n  storage_identifier: mcap\n".to_string(),
        );
        writer
            .write_metadata(&mcap::records::Metadata {
                name: "rosbag2".into(),
                metadata: meta,
            })
            .map_err(|e| io(&e))?;
        Ok(Recorder {
            writer,
            path: p,
            channels: Vec::new(),
            schemas: BTreeMap::new(),
            buf: Vec::with_capacity(1 << 16),
        })
    }

    /// A channel for `topic` of `msg_type` (`pkg/msg/Type`).
    pub fn channel(
        &mut self,
        topic: &str,
        msg_type: &str,
        qos: Qos,
    ) -> Result<Channel, RecordError> {
        let io = |e: mcap::McapError| io_error(&self.path, e);
        let schema = match self.schemas.get(msg_type) {
            Some(&id) => id,
            None => {
                let text =
                    ros2msg(msg_type).ok_or_else(|| RecordError::UnknownType(msg_type.into()))?;
                let id = self
                    .writer
                    .add_schema(msg_type, "ros2msg", text.as_bytes())
                    .map_err(io)?;
                self.schemas.insert(msg_type.to_string(), id);
                id
            }
        };
        let mut meta = BTreeMap::new();
        meta.insert("offered_qos_profiles".to_string(), qos.yaml());
        let id = self
            .writer
            .add_channel(schema, topic, "cdr", &meta)
            .map_err(|e| io_error(&self.path, e))?;
        self.channels.push((topic.to_string(), 0));
        Ok(Channel(self.channels.len() - 1, id))
    }

    /// Write already-encoded CDR bytes on `ch` (a received message, as it came).
    fn write_bytes(&mut self, ch: Channel, log_ns: u64, data: &[u8]) -> Result<(), RecordError> {
        let (_, seq) = &mut self.channels[ch.0];
        *seq += 1;
        let header = MessageHeader {
            channel_id: ch.1,
            sequence: *seq,
            log_time: log_ns,
            publish_time: log_ns,
        };
        self.writer
            .write_to_known_channel(&header, data)
            .map_err(|e| io_error(&self.path, e))
    }

    /// Write the last chunk, the summary and the indexes.
    pub fn finish(mut self) -> Result<(), RecordError> {
        let path = self.path.clone();
        self.writer.finish().map_err(|e| io_error(&path, e))?;
        use std::io::Write;
        self.writer
            .into_inner()
            .flush()
            .map_err(|e| io_error(&path, e))
    }
}

/// What a [`Sink`] write returns.
pub type Written = Result<(), RecordError>;

/// Where messages are recorded: a [`Recorder`] itself, or a [`RecordSender`] to one that writes
/// on its own thread.
pub trait Sink {
    /// `msg` on `ch`, logged at `log_ns` (receive or publish time; sim time in replay).
    fn write<T: Serialize>(&mut self, ch: Channel, log_ns: u64, msg: &T) -> Written;
    /// Already-encoded CDR bytes on `ch` (a received message, as it came).
    fn write_raw(&mut self, ch: Channel, log_ns: u64, data: &[u8]) -> Written;
}

impl Sink for Recorder {
    fn write<T: Serialize>(&mut self, ch: Channel, log_ns: u64, msg: &T) -> Written {
        // The scratch buffer is lent out while write_bytes borrows self (no allocation).
        let mut buf = std::mem::take(&mut self.buf);
        let r = to_cdr(msg, &mut buf)
            .map_err(|m| RecordError::Message {
                path: self.path.clone(),
                topic: self.channels[ch.0].0.clone(),
                msg: m.0,
            })
            .and_then(|()| self.write_bytes(ch, log_ns, &buf));
        self.buf = buf;
        r
    }
    fn write_raw(&mut self, ch: Channel, log_ns: u64, data: &[u8]) -> Written {
        self.write_bytes(ch, log_ns, data)
    }
}

enum Job {
    Write(Channel, u64, Vec<u8>),
    Finish,
}

/// A [`Recorder`] on its own thread: the node's physics loop and skin thread hand it encoded
/// messages and never wait for compression or the disk (a skin message of the coated Panda
/// takes milliseconds to compress).
pub struct RecorderThread {
    tx: std::sync::mpsc::SyncSender<Job>,
    thread: std::thread::JoinHandle<Result<(), RecordError>>,
    path: String,
}

/// A handle that records through a [`RecorderThread`] (cloneable, for other threads).
#[derive(Clone)]
pub struct RecordSender {
    tx: std::sync::mpsc::SyncSender<Job>,
    path: String,
}

impl RecorderThread {
    /// Starts writing `rec` (its channels already made) on a new thread.
    pub fn start(mut rec: Recorder) -> RecorderThread {
        let path = rec.path.clone();
        // Room for seconds of outputs; a writer that falls that far behind slows the sender.
        let (tx, rx) = std::sync::mpsc::sync_channel::<Job>(4096);
        let thread = std::thread::spawn(move || {
            background_priority();
            while let Ok(job) = rx.recv() {
                match job {
                    Job::Write(ch, ns, data) => rec.write_bytes(ch, ns, &data)?,
                    Job::Finish => break,
                }
            }
            rec.finish()
        });
        RecorderThread { tx, thread, path }
    }

    pub fn sender(&self) -> RecordSender {
        RecordSender {
            tx: self.tx.clone(),
            path: self.path.clone(),
        }
    }

    /// Writes what was queued, then the summary and indexes; the first error the writer met.
    pub fn finish(self) -> Result<(), RecordError> {
        let _ = self.tx.send(Job::Finish);
        self.thread
            .join()
            .unwrap_or_else(|_| Err(io_error(&self.path, "the recording thread panicked")))
    }
}

impl Sink for RecordSender {
    fn write<T: Serialize>(&mut self, ch: Channel, log_ns: u64, msg: &T) -> Written {
        let mut buf = Vec::new();
        to_cdr(msg, &mut buf).map_err(|m| RecordError::Message {
            path: self.path.clone(),
            topic: format!("channel {}", ch.1),
            msg: m.0,
        })?;
        self.send(ch, log_ns, buf)
    }
    fn write_raw(&mut self, ch: Channel, log_ns: u64, data: &[u8]) -> Written {
        self.send(ch, log_ns, data.to_vec())
    }
}

impl RecordSender {
    fn send(&self, ch: Channel, log_ns: u64, data: Vec<u8>) -> Result<(), RecordError> {
        self.tx
            .send(Job::Write(ch, log_ns, data))
            .map_err(|_| io_error(&self.path, "the recording stopped (see the error before)"))
    }
}

/// Puts the calling thread in Linux's SCHED_IDLE class: the recorder and the skin thread then
/// give way at once to the physics loop when it wakes (with nice levels alone a waking thread
/// still waited out the scheduler's granularity: measured here, ~1 % of the Panda demo's steps
/// ended > 1 ms late, at worst 3–19 ms). Unprivileged; failure leaves the thread as it was.
pub fn background_priority() {
    // SAFETY: a plain syscall on the calling thread (pid 0), with a zeroed parameter.
    unsafe {
        let param: libc::sched_param = std::mem::zeroed();
        libc::sched_setscheduler(0, libc::SCHED_IDLE, &param);
    }
}
