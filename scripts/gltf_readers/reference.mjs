// The reference joint positions of `clipgraph fk` CSV, in metres.
import { readFileSync } from 'node:fs';

/** frame -> joint name -> [x, y, z], the CSV values times `scale`. */
export function readReference(csv, scale) {
  const frames = new Map();
  for (const line of readFileSync(csv, 'utf8').trim().split('\n').slice(1)) {
    const [f, name, x, y, z] = line.split(',');
    if (!frames.has(+f)) frames.set(+f, new Map());
    frames.get(+f).set(name, [x * scale, y * scale, z * scale]);
  }
  return frames;
}

/** The median over frames of the joints' vertical (y) extent. */
export function bodyHeight(frames) {
  const extents = [...frames.values()].map((joints) => {
    const ys = [...joints.values()].map((p) => p[1]);
    return Math.max(...ys) - Math.min(...ys);
  });
  extents.sort((a, b) => a - b);
  return extents[Math.floor(extents.length / 2)];
}
