// three.js client probe for glTF: load a .glb/.gltf with three/examples/jsm/loaders/GLTFLoader.js in
// Node (no DOM), play its first animation with an AnimationMixer on the loaded scene, and write the
// world position of every node at every key time of the clip.
//
// usage: node tools/gltf_probe_three.mjs IN.glb OUT.csv [--three DIR]
//
// Output CSV `frame,joint,x,y,z` (as shared/tools/clients' probes): frame k is the clip's k-th key
// time (the loader's own float32 times), joint is the glTF node's name as written in the file (three.js
// renames nodes with PropertyBinding.sanitizeNodeName; the probe maps its objects back to node indices
// through parser.associations), x,y,z = Object3D.getWorldPosition() after mixer evaluation.
// three is found in --three DIR, $VTMOTION_THREE_DIR, $THREE_DIR, ./build/threejs or
// /tmp/threejs-client (a folder with build/three.module.js, or an npm prefix holding node_modules/three).
import { readFileSync, writeFileSync, existsSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';

function usage(msg) {
	if (msg) console.error(msg);
	console.error('usage: node gltf_probe_three.mjs IN.glb OUT.csv [--three DIR]');
	process.exit(2);
}
const args = process.argv.slice(2);
const pos = [];
let threeArg = null;
for (let i = 0; i < args.length; i++) {
	if (args[i] === '--three') threeArg = args[++i];
	else if (args[i].startsWith('--')) usage('unknown option ' + args[i]);
	else pos.push(args[i]);
}
if (pos.length !== 2) usage();
const [inPath, outPath] = pos;

const candidates = [threeArg, process.env.VTMOTION_THREE_DIR, process.env.THREE_DIR, join(process.cwd(), 'build/threejs'),
	'/tmp/threejs-client'].filter(Boolean);
let threeDir = null;
for (const c of candidates) {
	const d = existsSync(join(c, 'build/three.module.js')) ? c : join(c, 'node_modules/three');
	if (existsSync(join(d, 'build/three.module.js'))) { threeDir = resolve(d); break; }
}
if (!threeDir) usage('three not found (tools/install_clients.sh installs it); pass --three DIR');
const THREE = await import(pathToFileURL(join(threeDir, 'build/three.module.js')).href);
const { GLTFLoader } = await import(pathToFileURL(join(threeDir, 'examples/jsm/loaders/GLTFLoader.js')).href);

const bytes = readFileSync(inPath);
const data = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
const gltf = await new Promise((ok, fail) => new GLTFLoader().parse(data, '', ok, fail));
const json = gltf.parser.json;

// node index -> the object three.js made for it
const objectOf = new Map();
gltf.scene.traverse(o => {
	const a = gltf.parser.associations.get(o);
	if (a && a.nodes !== undefined && !objectOf.has(a.nodes)) objectOf.set(a.nodes, o);
});
const missing = json.nodes.map((n, i) => i).filter(i => !objectOf.has(i));
if (missing.length) { console.error(`nodes not in the scene: ${missing.join(', ')}`); process.exit(1); }

const clip = gltf.animations[0];
const times = clip ? clip.tracks[0].times : [0];
const mixer = new THREE.AnimationMixer(gltf.scene);
const action = clip ? mixer.clipAction(clip) : null;
if (action) { action.setLoop(THREE.LoopOnce); action.clampWhenFinished = true; }
const rows = ['frame,joint,x,y,z'];
const p = new THREE.Vector3();
for (let f = 0; f < times.length; f++) {
	if (action) { action.reset(); action.play(); action.time = times[f]; mixer.update(0); }
	gltf.scene.updateMatrixWorld(true);
	for (let i = 0; i < json.nodes.length; i++) {
		objectOf.get(i).getWorldPosition(p);
		const name = json.nodes[i].name;
		const field = /[",\n\r]/.test(name) ? '"' + name.replace(/"/g, '""') + '"' : name;
		rows.push(`${f},${field},${p.x.toFixed(6)},${p.y.toFixed(6)},${p.z.toFixed(6)}`);
	}
}
writeFileSync(outPath, rows.join('\n') + '\n');
console.log(`three ${THREE.REVISION}: ${json.nodes.length} nodes, ${times.length} frames, ${clip ? clip.tracks.length : 0} tracks`);
