//! Channels for viewers that know only standard ROS 2 types, derived from a session's own
//! messages when the logger writes the finished file (`order`). Z-COACH's topics carry its
//! own schemas, which rerun's MCAP importer decodes by reflection but does not draw; these
//! `viz/` channels repeat what a person wants to see in the types it does draw:
//!
//! | topic | type | what rerun draws |
//! |---|---|---|
//! | `viz/controls` | `sensor_msgs/msg/JointState` | 12 named series: steer, throttle and brake of the student, the agent and the blend, and the three alphas |
//! | `viz/car` | `sensor_msgs/msg/JointState` | speed (m/s) and progress along the lap (%) |
//! | `viz/position` | `sensor_msgs/msg/PointCloud2` | the car (x, y, 0), a point per tick, in 3-D |
//! | `viz/path` | `sensor_msgs/msg/PointCloud2` | each trial's whole path, at the trial's last tick |
//!
//! They hold nothing the Z-COACH topics do not; the project's readers skip them. The CDR is
//! written here by hand (XCDR1, little endian, the ROS 2 layout of these types).

use crate::Recording;
use std::collections::BTreeMap;

/// The prefix of the derived channels.
pub const PREFIX: &str = "viz/";

/// Whether a topic is one of the derived channels, which every Z-COACH reader skips.
pub fn is_derived(topic: &str) -> bool {
    topic.starts_with(PREFIX)
}

const HEADER_AND_TIME: &str =
    "================================================================================
MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id
================================================================================
MSG: builtin_interfaces/Time
int32 sec
uint32 nanosec";

pub const JOINT_STATE: &str = "sensor_msgs/msg/JointState";
pub const POINT_CLOUD2: &str = "sensor_msgs/msg/PointCloud2";

/// The ros2msg schema text of a type, with its dependencies.
pub fn schema_text(name: &str) -> String {
    match name {
        JOINT_STATE => format!(
            "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort\n{HEADER_AND_TIME}\n"
        ),
        _ => format!(
            "std_msgs/Header header\nuint32 height\nuint32 width\nsensor_msgs/PointField[] fields\nbool is_bigendian\nuint32 point_step\nuint32 row_step\nuint8[] data\nbool is_dense\n{HEADER_AND_TIME}\n================================================================================\nMSG: sensor_msgs/PointField\nuint8 INT8=1\nuint8 UINT8=2\nuint8 INT16=3\nuint8 UINT16=4\nint32 INT32=5\nuint8 UINT32=6\nuint8 FLOAT32=7\nuint8 FLOAT64=8\nstring name\nuint32 offset\nuint8 datatype\nuint32 count\n"
        ),
    }
}

/// One derived message.
pub struct VizMessage {
    pub topic: &'static str,
    pub schema: &'static str,
    pub log_time: u64,
    pub data: Vec<u8>,
}

/// XCDR1 little-endian, aligned from the start of the body (after the 4-byte header).
struct Cdr(Vec<u8>);

impl Cdr {
    fn new() -> Self {
        Cdr(vec![0x00, 0x01, 0x00, 0x00])
    }
    fn align(&mut self, n: usize) {
        while !(self.0.len() - 4).is_multiple_of(n) {
            self.0.push(0);
        }
    }
    fn u8(&mut self, v: u8) {
        self.0.push(v);
    }
    fn u32(&mut self, v: u32) {
        self.align(4);
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.align(8);
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn string(&mut self, s: &str) {
        self.u32(s.len() as u32 + 1);
        self.0.extend_from_slice(s.as_bytes());
        self.0.push(0);
    }
    /// `std_msgs/Header` with the sim time as its stamp.
    fn header(&mut self, time_ns: u64, frame: &str) {
        self.u32((time_ns / 1_000_000_000) as u32);
        self.u32((time_ns % 1_000_000_000) as u32);
        self.string(frame);
    }
}

fn joint_state(time_ns: u64, names: &[&str], values: &[f64]) -> Vec<u8> {
    let mut c = Cdr::new();
    c.header(time_ns, "");
    c.u32(names.len() as u32);
    for n in names {
        c.string(n);
    }
    c.u32(values.len() as u32);
    for v in values {
        c.f64(*v);
    }
    c.u32(0);
    c.u32(0);
    c.0
}

fn point_cloud(time_ns: u64, points: &[[f32; 3]]) -> Vec<u8> {
    let mut c = Cdr::new();
    c.header(time_ns, "map");
    c.u32(1);
    c.u32(points.len() as u32);
    c.u32(3);
    for (i, name) in ["x", "y", "z"].iter().enumerate() {
        c.string(name);
        c.u32(4 * i as u32);
        c.u8(7); // FLOAT32
        c.u32(1);
    }
    c.u8(0); // little endian
    c.u32(12);
    c.u32(12 * points.len() as u32);
    c.u32(12 * points.len() as u32);
    for p in points {
        for v in p {
            c.0.extend_from_slice(&v.to_le_bytes());
        }
    }
    c.u8(1); // dense
    c.0
}

const CONTROL_NAMES: [&str; 12] = [
    "steer student",
    "steer agent",
    "steer applied",
    "throttle student",
    "throttle agent",
    "throttle applied",
    "brake student",
    "brake agent",
    "brake applied",
    "alpha steer",
    "alpha throttle",
    "alpha brake",
];

/// The derived messages of a recording, in log-time order per topic. `time_of` gives a
/// tick's log time (the logger's sim time).
pub fn messages(r: &Recording, time_of: impl Fn(u64) -> u64) -> Vec<VizMessage> {
    let mut out = Vec::new();
    let students: BTreeMap<u64, _> = r.students.iter().map(|s| (s.tick, s)).collect();
    let agents: BTreeMap<u64, _> = r.agents.iter().map(|a| (a.tick, a)).collect();
    for a in &r.applied {
        let (Some(s), Some(g)) = (students.get(&a.tick), agents.get(&a.tick)) else {
            continue;
        };
        let values = [
            s.steer,
            g.steer,
            a.steer,
            s.throttle,
            g.throttle,
            a.throttle,
            s.brake,
            g.brake,
            a.brake,
            a.alpha_steer,
            a.alpha_throttle,
            a.alpha_brake,
        ];
        let t = time_of(a.tick);
        out.push(VizMessage {
            topic: "viz/controls",
            schema: JOINT_STATE,
            log_time: t,
            data: joint_state(t, &CONTROL_NAMES, &values),
        });
    }
    for s in &r.states {
        let t = time_of(s.tick);
        out.push(VizMessage {
            topic: "viz/car",
            schema: JOINT_STATE,
            log_time: t,
            data: joint_state(
                t,
                &["speed (m/s)", "progress (%)"],
                &[s.speed, 100.0 * s.progress],
            ),
        });
        out.push(VizMessage {
            topic: "viz/position",
            schema: POINT_CLOUD2,
            log_time: t,
            data: point_cloud(t, &[[s.x as f32, s.y as f32, 0.0]]),
        });
    }
    for trial in r.states.chunk_by(|a, b| a.trial == b.trial) {
        let last = trial[trial.len() - 1].tick;
        let points: Vec<[f32; 3]> = trial
            .iter()
            .map(|s| [s.x as f32, s.y as f32, 0.0])
            .collect();
        let t = time_of(last);
        out.push(VizMessage {
            topic: "viz/path",
            schema: POINT_CLOUD2,
            log_time: t,
            data: point_cloud(t, &points),
        });
    }
    out
}
