// Reads a glTF file of ours with three.js' GLTFLoader (parsed from memory,
// no DOM), plays its first animation with an AnimationMixer at every key
// time and compares each joint's world position with a reference: the CSV
// of `clipgraph fk` (frame,joint,x,y,z) times a scale to metres.
// Usage: node three_check.mjs FILE.glb|FILE.gltf FK.csv SCALE LABEL
import { readFileSync } from 'node:fs';
import { AnimationMixer, LoopOnce, Vector3 } from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { readReference, bodyHeight } from './reference.mjs';

// three.js' FileLoader (which reads a .gltf's data: URI through fetch)
// reports progress with the DOM's ProgressEvent, which Node lacks.
globalThis.ProgressEvent ??= class ProgressEvent extends Event {
  constructor(type, init = {}) {
    super(type);
    Object.assign(this, init);
  }
};

const [file, csv, scaleText, label] = process.argv.slice(2);
const reference = readReference(csv, Number(scaleText));
const bytes = readFileSync(file);
const input = file.endsWith('.gltf')
  ? bytes.toString('utf8')
  : bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
const gltf = await new Promise((resolve, reject) => new GLTFLoader().parse(input, '', resolve, reject));

// Node index -> the Object3D three.js made of it.
const objects = new Map();
gltf.scene.traverse((o) => {
  const a = gltf.parser.associations.get(o);
  if (a && a.nodes !== undefined) objects.set(a.nodes, o);
});
const json = gltf.parser.json;
const joints = json.skins[0].joints.map((n) => ({ name: json.nodes[n].name, object: objects.get(n) }));
const clip = gltf.animations[0];
const mixer = new AnimationMixer(gltf.scene);
const action = mixer.clipAction(clip);
action.setLoop(LoopOnce);
action.clampWhenFinished = true;
action.play();
const times = clip.tracks[0].times;
if (times.length !== reference.size) throw new Error(`${times.length} keys, ${reference.size} reference frames`);
let worst = 0;
const p = new Vector3();
for (let f = 0; f < times.length; f++) {
  mixer.setTime(times[f]);
  gltf.scene.updateMatrixWorld(true);
  const expected = reference.get(f);
  for (const { name, object } of joints) {
    const r = expected.get(name);
    if (!r || !object) throw new Error(`joint ${name} missing`);
    object.getWorldPosition(p);
    worst = Math.max(worst, Math.hypot(p.x - r[0], p.y - r[1], p.z - r[2]));
  }
}
const height = bodyHeight(reference);
const relative = worst / height;
console.log(`three.js  ${relative <= 1e-4 ? 'ok  ' : 'FAIL'}  ${label}  joints=${joints.length} frames=${times.length} max error ${worst.toExponential(2)} m = ${relative.toExponential(2)} of body height (${height.toFixed(3)} m)`);
if (!(relative <= 1e-4)) process.exit(1);
