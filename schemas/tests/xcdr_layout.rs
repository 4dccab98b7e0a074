//! Proves, field by field, that each payload's `#[repr(C)]` bytes are its little-endian XCDR1
//! encoding under its own ros2msg schema text.
//!
//! The encoder here is written from the CDR rules alone (each primitive aligned to its size
//! relative to the body start, fixed arrays without a length, little-endian), and it walks the
//! schema text: every value a test gives must be the schema's next field, with the schema's
//! type. So a field missing from the schema, out of order, of another width or misaligned in
//! the struct fails the test.

use zcoach_schemas::cdr::{CDR_LE_HEADER, encode};
use zcoach_schemas::*;

/// A field value, as the schema types it.
#[derive(Debug, Clone, Copy)]
enum V {
    U8(u8),
    U32(u32),
    U64(u64),
    I64(i64),
    F64(f64),
}

struct SchemaField {
    ty: String,
    name: String,
    /// Fixed array length, if any.
    len: Option<usize>,
}

fn parse_schema(text: &str) -> Vec<SchemaField> {
    text.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .map(|l| {
            let mut it = l.split_whitespace();
            let ty = it.next().unwrap();
            let name = it.next().unwrap().to_string();
            assert!(it.next().is_none(), "one field per line: {l}");
            match ty.split_once('[') {
                Some((base, rest)) => SchemaField {
                    ty: base.to_string(),
                    name,
                    len: Some(rest.trim_end_matches(']').parse().unwrap()),
                },
                None => SchemaField {
                    ty: ty.to_string(),
                    name,
                    len: None,
                },
            }
        })
        .collect()
}

struct Cdr {
    fields: Vec<SchemaField>,
    next: usize,
    body: Vec<u8>,
}

impl Cdr {
    fn new(schema: &str) -> Self {
        Self {
            fields: parse_schema(schema),
            next: 0,
            body: Vec::new(),
        }
    }

    fn align(&mut self, n: usize) {
        while !self.body.len().is_multiple_of(n) {
            self.body.push(0);
        }
    }

    fn put(&mut self, v: V) {
        match v {
            V::U8(x) => self.body.push(x),
            V::U32(x) => {
                self.align(4);
                self.body.extend(x.to_le_bytes())
            }
            V::U64(x) => {
                self.align(8);
                self.body.extend(x.to_le_bytes())
            }
            V::I64(x) => {
                self.align(8);
                self.body.extend(x.to_le_bytes())
            }
            V::F64(x) => {
                self.align(8);
                self.body.extend(x.to_le_bytes())
            }
        }
    }

    fn type_name(v: V) -> &'static str {
        match v {
            V::U8(_) => "uint8",
            V::U32(_) => "uint32",
            V::U64(_) => "uint64",
            V::I64(_) => "int64",
            V::F64(_) => "float64",
        }
    }

    fn field(&mut self, name: &str, values: &[V]) -> &mut Self {
        let f = self.fields.get(self.next).unwrap_or_else(|| {
            panic!(
                "`{name}` is not in the schema (it has {} fields)",
                self.next
            )
        });
        assert_eq!(
            f.name, name,
            "schema field {} is `{}`, not `{name}`",
            self.next, f.name
        );
        assert_eq!(f.len.unwrap_or(1), values.len(), "array length of `{name}`");
        for &v in values {
            assert_eq!(f.ty, Self::type_name(v), "type of `{name}`");
        }
        self.next += 1;
        for &v in values {
            self.put(v);
        }
        self
    }

    fn one(&mut self, name: &str, v: V) -> &mut Self {
        self.field(name, &[v])
    }

    fn bytes(&mut self, name: &str, b: &[u8]) -> &mut Self {
        let vals: Vec<V> = b.iter().map(|&x| V::U8(x)).collect();
        self.field(name, &vals)
    }

    fn finish<M: Message>(&self, msg: &M) {
        assert_eq!(self.next, self.fields.len(), "schema fields left unencoded");
        let mut expected = CDR_LE_HEADER.to_vec();
        expected.extend(&self.body);
        assert_eq!(
            encode(msg),
            expected,
            "{}: struct bytes differ from the CDR encoding",
            M::SCHEMA_NAME
        );
    }
}

/// Distinct, non-trivial values so a swapped field cannot pass.
fn f(i: u32) -> f64 {
    1.5 + i as f64 * 0.123_456_789
}

#[test]
fn sim_state() {
    let m = SimState {
        tick: 123_456_789_012,
        run_tick: 77,
        x: f(1),
        y: f(2),
        yaw: f(3),
        vx: f(4),
        vy: f(5),
        yaw_rate: f(6),
        rpm: f(7),
        ax: f(8),
        ay: f(9),
        wheel_angle: f(10),
        speed: f(11),
        s: f(12),
        d: f(13),
        progress: f(14),
        off_track: f(15),
        lap_time: f(16),
        trial: 5,
        run: 2,
        gear: 3,
        lane_invasions: 9,
        laps: 1,
        stage: 4,
        lane_invasion: 1,
        lap_completed: 0,
        held: 1,
    };
    let mut c = Cdr::new(SimState::SCHEMA);
    c.one("tick", V::U64(m.tick))
        .one("run_tick", V::U64(m.run_tick));
    for (name, v) in [
        ("x", m.x),
        ("y", m.y),
        ("yaw", m.yaw),
        ("vx", m.vx),
        ("vy", m.vy),
        ("yaw_rate", m.yaw_rate),
        ("rpm", m.rpm),
        ("ax", m.ax),
        ("ay", m.ay),
        ("wheel_angle", m.wheel_angle),
        ("speed", m.speed),
        ("s", m.s),
        ("d", m.d),
        ("progress", m.progress),
        ("off_track", m.off_track),
        ("lap_time", m.lap_time),
    ] {
        c.one(name, V::F64(v));
    }
    c.one("trial", V::U32(m.trial))
        .one("run", V::U32(m.run))
        .one("gear", V::U32(m.gear))
        .one("lane_invasions", V::U32(m.lane_invasions))
        .one("laps", V::U32(m.laps))
        .one("stage", V::U8(m.stage))
        .one("lane_invasion", V::U8(m.lane_invasion))
        .one("lap_completed", V::U8(m.lap_completed))
        .one("held", V::U8(m.held))
        .finish(&m);
}

#[test]
fn sim_event() {
    let m = SimEvent {
        tick: 42,
        value: f(1),
        trial: 3,
        run: 1,
        kind: 4,
        reason: 1,
        reserved: [0; 6],
    };
    Cdr::new(SimEvent::SCHEMA)
        .one("tick", V::U64(m.tick))
        .one("value", V::F64(m.value))
        .one("trial", V::U32(m.trial))
        .one("run", V::U32(m.run))
        .one("kind", V::U8(m.kind))
        .one("reason", V::U8(m.reason))
        .bytes("reserved", &m.reserved)
        .finish(&m);
}

#[test]
fn student_input() {
    let m = StudentInput {
        tick: 9,
        steer: -f(1),
        throttle: f(2),
        brake: f(3),
        trial: 2,
        source: 3,
        reset_request: 1,
        reserved: [0; 2],
    };
    Cdr::new(StudentInput::SCHEMA)
        .one("tick", V::U64(m.tick))
        .one("steer", V::F64(m.steer))
        .one("throttle", V::F64(m.throttle))
        .one("brake", V::F64(m.brake))
        .one("trial", V::U32(m.trial))
        .one("source", V::U8(m.source))
        .one("reset_request", V::U8(m.reset_request))
        .bytes("reserved", &m.reserved)
        .finish(&m);
}

#[test]
fn agent_command() {
    let m = AgentCommand {
        tick: 10,
        steer: f(1),
        throttle: f(2),
        brake: f(3),
        distance_to_expert: f(4),
        target_speed: f(5),
        target_x: f(6),
        target_y: f(7),
        trial: 8,
        reserved: 0,
    };
    Cdr::new(AgentCommand::SCHEMA)
        .one("tick", V::U64(m.tick))
        .one("steer", V::F64(m.steer))
        .one("throttle", V::F64(m.throttle))
        .one("brake", V::F64(m.brake))
        .one("distance_to_expert", V::F64(m.distance_to_expert))
        .one("target_speed", V::F64(m.target_speed))
        .one("target_x", V::F64(m.target_x))
        .one("target_y", V::F64(m.target_y))
        .one("trial", V::U32(m.trial))
        .one("reserved", V::U32(m.reserved))
        .finish(&m);
}

#[test]
fn applied_command() {
    let m = AppliedCommand {
        tick: 11,
        steer: f(1),
        throttle: f(2),
        brake: f(3),
        alpha_steer: 0.8,
        alpha_throttle: 0.05,
        alpha_brake: 0.0,
        trial: 4,
        mode: 3,
        skill: 2,
        forced_student: 1,
        reset_request: 0,
    };
    Cdr::new(AppliedCommand::SCHEMA)
        .one("tick", V::U64(m.tick))
        .one("steer", V::F64(m.steer))
        .one("throttle", V::F64(m.throttle))
        .one("brake", V::F64(m.brake))
        .one("alpha_steer", V::F64(m.alpha_steer))
        .one("alpha_throttle", V::F64(m.alpha_throttle))
        .one("alpha_brake", V::F64(m.alpha_brake))
        .one("trial", V::U32(m.trial))
        .one("mode", V::U8(m.mode))
        .one("skill", V::U8(m.skill))
        .one("forced_student", V::U8(m.forced_student))
        .one("reset_request", V::U8(m.reset_request))
        .finish(&m);
}

#[test]
fn coach_command() {
    let m = CoachCommand {
        tick: 3600,
        time_limit: 180.0,
        alpha_steer: 0.0,
        alpha_throttle: 0.8,
        alpha_brake: 0.8,
        trial: 6,
        stage_trial: 0,
        stage: 4,
        mode: 3,
        skill: 0,
        condition: 2,
        practice: 1,
        finished: 0,
        reserved: [0; 2],
        participant: text::pack("P-07").unwrap(),
    };
    Cdr::new(CoachCommand::SCHEMA)
        .one("tick", V::U64(m.tick))
        .one("time_limit", V::F64(m.time_limit))
        .one("alpha_steer", V::F64(m.alpha_steer))
        .one("alpha_throttle", V::F64(m.alpha_throttle))
        .one("alpha_brake", V::F64(m.alpha_brake))
        .one("trial", V::U32(m.trial))
        .one("stage_trial", V::U32(m.stage_trial))
        .one("stage", V::U8(m.stage))
        .one("mode", V::U8(m.mode))
        .one("skill", V::U8(m.skill))
        .one("condition", V::U8(m.condition))
        .one("practice", V::U8(m.practice))
        .one("finished", V::U8(m.finished))
        .bytes("reserved", &m.reserved)
        .bytes("participant", &m.participant)
        .finish(&m);
}

#[test]
fn coach_event() {
    let m = CoachEvent {
        tick: 99,
        lap_time: f(1),
        progress: f(2),
        zpd_steer: f(3),
        zpd_throttle: -f(4),
        zpd_brake: f(5),
        trial: 2,
        lane_invasions: 7,
        kind: 1,
        stage: 2,
        skill: 255,
        completed: 1,
        from_skills: 0,
        reserved: [0; 3],
    };
    Cdr::new(CoachEvent::SCHEMA)
        .one("tick", V::U64(m.tick))
        .one("lap_time", V::F64(m.lap_time))
        .one("progress", V::F64(m.progress))
        .one("zpd_steer", V::F64(m.zpd_steer))
        .one("zpd_throttle", V::F64(m.zpd_throttle))
        .one("zpd_brake", V::F64(m.zpd_brake))
        .one("trial", V::U32(m.trial))
        .one("lane_invasions", V::U32(m.lane_invasions))
        .one("kind", V::U8(m.kind))
        .one("stage", V::U8(m.stage))
        .one("skill", V::U8(m.skill))
        .one("completed", V::U8(m.completed))
        .one("from_skills", V::U8(m.from_skills))
        .bytes("reserved", &m.reserved)
        .finish(&m);
}

#[test]
fn coach_feedback() {
    let m = CoachFeedback {
        tick: 1234,
        s: f(1),
        x: -f(2),
        y: f(3),
        trial: 4,
        category: 2,
        said: 5,
        reserved: [0; 2],
        text: zcoach_schemas::text::pack_lossy("stay on the racing line"),
    };
    Cdr::new(CoachFeedback::SCHEMA)
        .one("tick", V::U64(m.tick))
        .one("s", V::F64(m.s))
        .one("x", V::F64(m.x))
        .one("y", V::F64(m.y))
        .one("trial", V::U32(m.trial))
        .one("category", V::U8(m.category))
        .one("said", V::U8(m.said))
        .bytes("reserved", &m.reserved)
        .bytes("text", &m.text)
        .finish(&m);
}

#[test]
fn system_event() {
    let m = SystemEvent {
        tick: 500,
        value: -9,
        restarts: 1,
        kind: 1,
        process: 2,
        topic: 0,
        reserved: [0; 9],
    };
    Cdr::new(SystemEvent::SCHEMA)
        .one("tick", V::U64(m.tick))
        .one("value", V::I64(m.value))
        .one("restarts", V::U32(m.restarts))
        .one("kind", V::U8(m.kind))
        .one("process", V::U8(m.process))
        .one("topic", V::U8(m.topic))
        .bytes("reserved", &m.reserved)
        .finish(&m);
}

#[test]
fn control_request() {
    let mut m: ControlRequest = bytemuck::Zeroable::zeroed();
    m.tick = 3;
    m.kind = 4;
    m.by = 1;
    m.text[..4].copy_from_slice(b"note");
    Cdr::new(ControlRequest::SCHEMA)
        .one("tick", V::U64(m.tick))
        .one("kind", V::U8(m.kind))
        .one("by", V::U8(m.by))
        .bytes("reserved", &m.reserved)
        .bytes("text", &m.text)
        .finish(&m);
}

#[test]
fn gate_event() {
    let mut m: GateEvent = bytemuck::Zeroable::zeroed();
    m.tick = 7200;
    m.wait_s = f(2);
    m.trial = 3;
    m.kind = 1;
    m.by = 0;
    m.stage = 2;
    m.count = 3;
    m.text[..3].copy_from_slice(b"Go!");
    Cdr::new(GateEvent::SCHEMA)
        .one("tick", V::U64(m.tick))
        .one("wait_s", V::F64(m.wait_s))
        .one("trial", V::U32(m.trial))
        .one("kind", V::U8(m.kind))
        .one("by", V::U8(m.by))
        .one("stage", V::U8(m.stage))
        .one("count", V::U8(m.count))
        .bytes("text", &m.text)
        .finish(&m);
}

#[test]
fn student_truth() {
    let m = StudentTruth {
        tick: 40,
        steer: f(1),
        throttle: f(2),
        brake: f(3),
        rate_steer: f(4),
        rate_throttle: f(5),
        rate_brake: f(6),
        aggression: -f(7),
        trial: 3,
        run: 2,
        model: 2,
        best_skill: 1,
        weakest: 0,
        reserved: [0; 5],
    };
    Cdr::new(StudentTruth::SCHEMA)
        .one("tick", V::U64(m.tick))
        .one("steer", V::F64(m.steer))
        .one("throttle", V::F64(m.throttle))
        .one("brake", V::F64(m.brake))
        .one("rate_steer", V::F64(m.rate_steer))
        .one("rate_throttle", V::F64(m.rate_throttle))
        .one("rate_brake", V::F64(m.rate_brake))
        .one("aggression", V::F64(m.aggression))
        .one("trial", V::U32(m.trial))
        .one("run", V::U32(m.run))
        .one("model", V::U8(m.model))
        .one("best_skill", V::U8(m.best_skill))
        .one("weakest", V::U8(m.weakest))
        .bytes("reserved", &m.reserved)
        .finish(&m);
}

#[test]
fn schema_names_are_ros2_style_and_unique() {
    let names = [
        SimState::SCHEMA_NAME,
        SimEvent::SCHEMA_NAME,
        StudentInput::SCHEMA_NAME,
        StudentTruth::SCHEMA_NAME,
        AgentCommand::SCHEMA_NAME,
        AppliedCommand::SCHEMA_NAME,
        CoachCommand::SCHEMA_NAME,
        CoachEvent::SCHEMA_NAME,
        CoachFeedback::SCHEMA_NAME,
        SystemEvent::SCHEMA_NAME,
        ControlRequest::SCHEMA_NAME,
        GateEvent::SCHEMA_NAME,
    ];
    let mut sorted = names.to_vec();
    sorted.sort();
    sorted.dedup();
    assert_eq!(sorted.len(), names.len());
    assert!(names.iter().all(|n| n.starts_with("zcoach_msgs/msg/")));
}
