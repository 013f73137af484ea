#!/usr/bin/env node
// Plays a PX4-like autopilot for lz's tests over UDP on loopback, with node-mavlink (a third-party
// MAVLink v2 implementation: its own framing, CRC_EXTRA tables and message classes).
//
//  - Binds 127.0.0.1:<port> (0 = any free port) and prints "port N" on stdout.
//  - Waits for the pipeline's first datagram, then streams to its address: HEARTBEAT at
//    --heartbeat-hz, HIGHRES_IMU (or SCALED_IMU) from --imu CSV in real time, optionally DISTANCE_SENSOR.
//  - Decodes everything the pipeline sends and checks its CRC (node-mavlink's splitter counts
//    invalid packets), answers TIMESYNC requests, and ACKs COMMAND_LONG (after ignoring the first
//    --ignore-commands attempts, to exercise the retries).
//  - --clock-offset-s X gives the autopilot a clock of its own (CLOCK_MONOTONIC - X) for TIMESYNC
//    answers; --stamp now stamps each IMU sample with that clock as it goes out.
//  - Writes a JSON report to --report every 100 ms and when it gets SIGTERM.
//
// The IMU CSV: t_ns,gx,gy,gz,ax,ay,az per line (rad/s, m/s^2, the graph's IMU axes). --roll-deg R
// rotates the vectors into the autopilot's body axes by the inverse of the pipeline's
// mavlink.imu_roll_deg, as an FRD autopilot would send them.
'use strict';
const dgram = require('dgram');
const fs = require('fs');
const { MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV2, minimal, common } = require('node-mavlink');

function arg(name, def) {
  const i = process.argv.indexOf('--' + name);
  return i >= 0 && i + 1 < process.argv.length ? process.argv[i + 1] : def;
}
const port = Number(arg('port', '0'));
const imuPath = arg('imu', '');
const imuMsg = arg('imu-message', 'highres_imu');
const reportPath = arg('report', '');
const heartbeatHz = Number(arg('heartbeat-hz', '1'));
const stopHeartbeatAfterS = Number(arg('stop-heartbeat-after', '-1'));
const stopImuAfterS = Number(arg('stop-imu-after', '-1'));
const ignoreCommands = Number(arg('ignore-commands', '0'));
const rollDeg = Number(arg('roll-deg', '0'));
const distanceM = Number(arg('distance-m', '-1'));
const sysid = Number(arg('sysid', '1'));
// The autopilot's own clock: CLOCK_MONOTONIC minus this (it "booted" later than the host).
const clockOffsetNs = BigInt(Math.round(Number(arg('clock-offset-s', '0')) * 1e9));
// file: IMU times from the CSV (sim time, as a hardware-synced rig shares it); now: the autopilot's
// clock when the sample goes out (what the pipeline must map with TIMESYNC).
const stamp = arg('stamp', 'file');
const compid = Number(arg('compid', '1'));

const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };
const protocol = new MavLinkProtocolV2(sysid, compid);
let seq = 0;

// The IMU samples, rotated into the autopilot's axes: v_ap = Rx(-roll) v_imu.
const samples = [];
if (imuPath) {
  const c = Math.cos((-rollDeg * Math.PI) / 180), s = Math.sin((-rollDeg * Math.PI) / 180);
  const rot = (x, y, z) => [x, c * y - s * z, s * y + c * z];
  for (const line of fs.readFileSync(imuPath, 'utf8').split('\n')) {
    const f = line.trim().split(',');
    if (f.length < 7 || f[0].startsWith('#')) continue;
    const t = BigInt(f[0]);
    const g = rot(Number(f[1]), Number(f[2]), Number(f[3]));
    const a = rot(Number(f[4]), Number(f[5]), Number(f[6]));
    samples.push({ t, g, a });
  }
}

const report = {
  port: 0, peer: null, received: {}, crc_invalid: 0, unknown: 0, lz_safe: [], statustext: [], commands: [],
  acks_sent: 0, timesync_answered: 0, heartbeats_sent: 0, imu_sent: 0, imu_total: samples.length, done_imu: false,
  heartbeat_stopped_ns: null, imu_stopped_ns: null, last_heartbeat_sent_ns: null, last_imu_sent_ns: null,
};
const nowNs = () => process.hrtime.bigint();
const apClockNs = () => nowNs() - clockOffsetNs;
const writeReport = () => {
  if (reportPath) fs.writeFileSync(reportPath + '.tmp', JSON.stringify(report, (k, v) => (typeof v === 'bigint' ? v.toString() : v)));
  if (reportPath) fs.renameSync(reportPath + '.tmp', reportPath);
};

const sock = dgram.createSocket('udp4');
let peer = null;
const send = (msg) => {
  if (!peer) return;
  const buf = protocol.serialize(msg, seq);
  seq = (seq + 1) & 255;
  sock.send(buf, peer.port, peer.address);
};

const splitter = new MavLinkPacketSplitter({}, { onCrcError: () => {} });
const reader = splitter.pipe(new MavLinkPacketParser());
reader.on('data', (packet) => {
  const clazz = REGISTRY[packet.header.msgid];
  if (!clazz) return;
  const data = packet.protocol.data(packet.payload, clazz);
  report.received[clazz.MSG_NAME] = (report.received[clazz.MSG_NAME] || 0) + 1;
  if (clazz === common.NamedValueInt) {
    report.lz_safe.push({ name: data.name.replace(/\0+$/, ''), value: data.value, t_ms: data.timeBootMs });
  } else if (clazz === common.StatusText) {
    report.statustext.push({ severity: data.severity, text: data.text.replace(/\0+$/, '') });
  } else if (clazz === common.TimeSync) {
    if (data.tc1 === 0n || data.tc1 === 0) {
      const r = new common.TimeSync();
      r.tc1 = apClockNs();
      r.ts1 = BigInt(data.ts1);
      send(r);
      report.timesync_answered++;
    }
  } else if (clazz === common.CommandLong) {
    report.commands.push({ command: data.command, confirmation: data.confirmation,
      param1: data._param1, target_system: data.targetSystem, target_component: data.targetComponent, t_ns: nowNs() });
    if (report.commands.length > ignoreCommands) {
      const ack = new common.CommandAck();
      ack.command = data.command;
      ack.result = 0; // MAV_RESULT_ACCEPTED
      ack.targetSystem = packet.header.sysid;
      ack.targetComponent = packet.header.compid;
      send(ack);
      report.acks_sent++;
    }
  }
});

let t0 = null; // wall clock (ns) of the first sample's time
let next = 0;
let lastHeartbeat = 0n;
const hbPeriodNs = BigInt(Math.round(1e9 / heartbeatHz));
function tick() {
  if (!peer) return;
  const now = nowNs();
  const elapsedS = Number(now - t0) / 1e9;
  const hbOn = stopHeartbeatAfterS < 0 || elapsedS < stopHeartbeatAfterS;
  if (!hbOn && report.heartbeat_stopped_ns === null) report.heartbeat_stopped_ns = now;
  if (hbOn && now - lastHeartbeat >= hbPeriodNs) {
    const hb = new minimal.Heartbeat();
    hb.type = 2; // MAV_TYPE_QUADROTOR
    hb.autopilot = 12; // MAV_AUTOPILOT_PX4
    hb.baseMode = 0;
    hb.customMode = 0;
    hb.systemStatus = 4; // MAV_STATE_ACTIVE
    hb.mavlinkVersion = 3;
    send(hb);
    report.heartbeats_sent++;
    report.last_heartbeat_sent_ns = now;
    lastHeartbeat = now;
  }
  const imuOn = stopImuAfterS < 0 || elapsedS < stopImuAfterS;
  if (!imuOn && report.imu_stopped_ns === null) report.imu_stopped_ns = now;
  while (imuOn && next < samples.length && samples[next].t - samples[0].t <= now - t0) {
    const s = samples[next++];
    const tNs = stamp === 'now' ? apClockNs() : s.t;
    if (imuMsg === 'scaled_imu') {
      const m = new common.ScaledImu();
      m.timeBootMs = Number(tNs / 1000000n);
      [m.xgyro, m.ygyro, m.zgyro] = s.g.map((v) => Math.round(v * 1000));
      [m.xacc, m.yacc, m.zacc] = s.a.map((v) => Math.round(v / 9.80665e-3));
      send(m);
    } else {
      const m = new common.HighresImu();
      m.timeUsec = tNs / 1000n;
      [m.xgyro, m.ygyro, m.zgyro] = s.g;
      [m.xacc, m.yacc, m.zacc] = s.a;
      m.fieldsUpdated = 0x3f;
      send(m);
    }
    report.imu_sent++;
    report.last_imu_sent_ns = nowNs();
    if (distanceM > 0 && next % 10 === 0) {
      const d = new common.DistanceSensor();
      d.timeBootMs = Number(tNs / 1000000n);
      d.minDistance = 10;
      d.maxDistance = 4000;
      d.currentDistance = Math.round(distanceM * 100);
      d.orientation = 25; // MAV_SENSOR_ROTATION_PITCH_270: down
      send(d);
    }
  }
  if (next >= samples.length) report.done_imu = true;
}

sock.on('message', (buf, rinfo) => {
  if (!peer) {
    peer = { address: rinfo.address, port: rinfo.port };
    report.peer = peer;
    t0 = nowNs();
  }
  splitter.write(buf);
});
sock.bind(port, '127.0.0.1', () => {
  report.port = sock.address().port;
  process.stdout.write(`port ${report.port}\n`);
});
setInterval(tick, 1);
setInterval(() => {
  report.crc_invalid = splitter._invalidPackagesCount;
  report.unknown = splitter._unknownPackagesCount;
  writeReport();
}, 100);
process.on('SIGTERM', () => {
  report.crc_invalid = splitter._invalidPackagesCount;
  report.unknown = splitter._unknownPackagesCount;
  writeReport();
  process.exit(0);
});
