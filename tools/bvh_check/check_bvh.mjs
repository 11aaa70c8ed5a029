// Independent check of a monocap BVH export with three.js's BVHLoader.
//
// Usage: node check_bvh.mjs motion.bvh poses.json [--tol-m 0.001]
//
// Reads the BVH with three's BVHLoader (not monocap's reader), poses every
// bone at each frame from the clip's tracks (the keyframe values at index i,
// no interpolation), updates the world matrices, and compares the world
// position of each bone named like one of monocap's 16 joints, converted to
// camera axes (x, -y, -z), with poses.json frames[i].joints[name].camera
// where that joint is valid. Both files are in the same units (metres for a
// metric skeleton); the tolerance is in those units.
//
// Exit codes: 0 all within tolerance, 1 some joint above it, 2 bad usage or
// input (unreadable file, frame count mismatch, missing bone). A file with
// no valid joint to compare fails (exit 1): it proves nothing.

import { readFileSync } from 'node:fs';
import { BVHLoader } from 'three/examples/jsm/loaders/BVHLoader.js';
import { Vector3 } from 'three';

const JOINTS = [
  'pelvis', 'chest', 'neck_base', 'right_shoulder', 'right_elbow', 'right_wrist',
  'left_shoulder', 'left_elbow', 'left_wrist', 'right_hip', 'right_knee', 'right_ankle',
  'left_hip', 'left_knee', 'left_ankle', 'head',
];

function fail(message) {
  console.error(`check_bvh: ${message}`);
  process.exit(2);
}

function parseArgs(argv) {
  const positional = [];
  let tolerance = 0.001;
  for (let i = 0; i < argv.length; i++) {
    if (argv[i] === '--tol-m') {
      tolerance = Number(argv[++i]);
      if (!Number.isFinite(tolerance) || tolerance < 0) fail('--tol-m needs a non-negative number');
    } else if (argv[i] === '-h' || argv[i] === '--help') {
      console.log('usage: node check_bvh.mjs motion.bvh poses.json [--tol-m 0.001]');
      process.exit(0);
    } else {
      positional.push(argv[i]);
    }
  }
  if (positional.length !== 2) fail('usage: node check_bvh.mjs motion.bvh poses.json [--tol-m 0.001]');
  return { bvhPath: positional[0], posesPath: positional[1], tolerance };
}

function main() {
  const { bvhPath, posesPath, tolerance } = parseArgs(process.argv.slice(2));
  let text;
  let poses;
  try {
    text = readFileSync(bvhPath, 'utf8');
  } catch (e) {
    fail(`cannot read ${bvhPath}: ${e.message}`);
  }
  try {
    poses = JSON.parse(readFileSync(posesPath, 'utf8'));
  } catch (e) {
    fail(`cannot read ${posesPath}: ${e.message}`);
  }
  if (!poses || !Array.isArray(poses.frames)) fail(`${posesPath}: no "frames" array`);

  const { skeleton, clip } = new BVHLoader().parse(text);
  const bones = new Map();
  for (const bone of skeleton.bones) {
    if (bone.name !== 'ENDSITE' && !bones.has(bone.name)) bones.set(bone.name, bone);
  }
  for (const name of JOINTS) {
    if (!bones.has(name)) fail(`${bvhPath}: no bone named ${name}`);
  }

  // Tracks are named "<bone>.position" / "<bone>.quaternion".
  const tracks = [];
  let numFrames = -1;
  for (const track of clip.tracks) {
    const dot = track.name.lastIndexOf('.');
    const bone = bones.get(track.name.slice(0, dot));
    const property = track.name.slice(dot + 1);
    if (!bone || (property !== 'position' && property !== 'quaternion')) continue;
    tracks.push({ bone, property, values: track.values });
    if (numFrames < 0) numFrames = track.times.length;
    else if (numFrames !== track.times.length) fail(`${bvhPath}: tracks of different lengths`);
  }
  if (numFrames < 0) numFrames = 0;
  // Which BVH frame each poses.json frame is (metadata.bvh: the BVH fills the
  // frames absent from the input, so frame k is index first_index + k).
  const timeline = (poses.metadata && poses.metadata.bvh) || {};
  const expectedFrames = timeline.frames ?? poses.frames.length;
  if (numFrames !== expectedFrames) {
    fail(`${bvhPath} has ${numFrames} frames but ${posesPath} says ${expectedFrames}`);
  }
  const bvhFrameOf = poses.frames.map((f, i) =>
    timeline.gaps_filled ? f.index - (timeline.first_index ?? 0) : i);

  const root = skeleton.bones[0];
  const world = new Vector3();
  let maxError = 0;
  let worst = 'none';
  let compared = 0;
  for (let i = 0; i < poses.frames.length; i++) {
    const k = bvhFrameOf[i];
    if (!(k >= 0 && k < numFrames)) fail(`${posesPath}: frame ${i} maps to BVH frame ${k}`);
    for (const { bone, property, values } of tracks) {
      if (property === 'position') bone.position.fromArray(values, 3 * k);
      else bone.quaternion.fromArray(values, 4 * k);
    }
    root.updateMatrixWorld(true);
    const joints = poses.frames[i].joints || {};
    for (const name of JOINTS) {
      const expected = joints[name];
      if (!expected || expected.valid === false || !Array.isArray(expected.camera)) continue;
      bones.get(name).getWorldPosition(world);
      // BVH (base frame: X right, Y up, Z toward the camera) -> camera axes.
      const dx = world.x - expected.camera[0];
      const dy = -world.y - expected.camera[1];
      const dz = -world.z - expected.camera[2];
      const error = Math.sqrt(dx * dx + dy * dy + dz * dz);
      compared++;
      if (!(error <= maxError)) {
        maxError = error;
        worst = `frame ${i} joint ${name}`;
      }
    }
  }
  const ok = compared > 0 && maxError <= tolerance;
  if (compared === 0) console.error('check_bvh: no valid joint to compare');
  console.log(`three.js BVHLoader: ${numFrames} frames, ` +
              `${compared} joint positions compared, max error ${maxError.toExponential(3)} ` +
              `(${worst}), tolerance ${tolerance}: ${ok ? 'ok' : 'FAILED'}`);
  process.exit(ok ? 0 : 1);
}

main();
