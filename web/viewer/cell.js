// One viewer cell of the report page: an animated .glb (frame 0 + morph targets + one animation)
// parsed from its bytes, framed by its own bounds over every frame, with orbit controls.
import {
  AnimationMixer, Box3, Color, DirectionalLight, DoubleSide, HemisphereLight, MeshStandardMaterial,
  PerspectiveCamera, Scene, Vector2, Vector3,
} from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const COLORS = { generated: 0xd9813f, training: 0x5b83b7 };

export function decodeBase64(text) {
  const s = atob(text);
  const bytes = new Uint8Array(s.length);
  for (let i = 0; i < s.length; ++i) bytes[i] = s.charCodeAt(i);
  return bytes.buffer;
}

function parseGlb(buffer) {
  return new Promise((resolve, reject) => new GLTFLoader().parse(buffer, '', resolve, reject));
}

// Morph targets hold deltas from frame 0, so the box over all frames needs every frame's points.
function animatedBounds(root) {
  const box = new Box3();
  const p = new Vector3();
  const base = new Vector3();
  root.updateMatrixWorld(true);
  root.traverse((o) => {
    if (!o.isMesh) return;
    const pos = o.geometry.attributes.position;
    const targets = o.geometry.morphAttributes.position || [];
    const relative = o.geometry.morphTargetsRelative;
    for (let i = 0; i < pos.count; ++i) {
      base.fromBufferAttribute(pos, i);
      box.expandByPoint(p.copy(base).applyMatrix4(o.matrixWorld));
      for (const t of targets) {
        p.fromBufferAttribute(t, i);
        if (relative) p.add(base);
        box.expandByPoint(p.applyMatrix4(o.matrixWorld));
      }
    }
  });
  return box;
}

export class Cell {
  constructor(figure) {
    this.figure = figure;
    this.id = figure.dataset.model;
    this.kind = figure.dataset.kind;
    this.canvas = figure.querySelector('canvas');
    this.context = this.canvas.getContext('2d');
    this.dirty = true;
  }

  async load(bytes, background) {
    const gltf = await parseGlb(bytes);
    const scene = new Scene();
    scene.background = new Color(background);
    scene.add(new HemisphereLight(0xffffff, 0x8a8070, 1.6));
    const key = new DirectionalLight(0xffffff, 2.2);
    key.position.set(2, 3, 2.5);
    scene.add(key);
    const material = new MeshStandardMaterial({
      color: COLORS[this.kind] || COLORS.generated, roughness: 0.65, metalness: 0.0,
      flatShading: true, side: DoubleSide, // our .glb files carry no normals
    });
    let meshes = 0;
    gltf.scene.traverse((o) => { if (o.isMesh) { o.material = material; meshes += 1; } });
    if (meshes === 0) throw new Error('the file has no mesh');
    scene.add(gltf.scene);

    const box = animatedBounds(gltf.scene);
    const size = box.getSize(new Vector3());
    if (box.isEmpty() || !(size.length() > 0)) throw new Error('the mesh has no extent');
    const center = box.getCenter(new Vector3());
    const radius = size.length() / 2;
    const fov = 30;
    this.camera = new PerspectiveCamera(fov, 1, radius / 100, radius * 100);
    // Three-quarter view: the data's +x is the animal's front, +y up.
    const dir = new Vector3(1.0, 0.55, 1.35).normalize();
    // The box's half diagonal overestimates the animal's extent: a little closer fills the cell.
    const distance = (radius / Math.sin((fov / 2) * Math.PI / 180)) * 0.8;
    this.camera.position.copy(center).addScaledVector(dir, distance);
    this.controls = new OrbitControls(this.camera, this.canvas);
    this.controls.target.copy(center);
    this.controls.update();
    this.controls.addEventListener('change', () => { this.dirty = true; });

    const clip = gltf.animations[0];
    let targets = 0;
    gltf.scene.traverse((o) => { if (o.isMesh) targets = Math.max(targets, (o.morphTargetInfluences || []).length); });
    this.frames = targets + 1;
    if (clip && clip.duration > 0) {
      this.mixer = new AnimationMixer(gltf.scene);
      this.mixer.clipAction(clip).play();
      this.duration = clip.duration;
      this.fps = (this.frames - 1) / clip.duration;
    } else {
      this.duration = 0;
      this.fps = 12;
    }
    this.scene = scene;
    this.figure.classList.add('loaded');
  }

  // Seconds on the page's clock -> this model's time: each model loops over its own frames,
  // holding its last frame for one frame's time before it starts again.
  setTime(seconds) {
    if (!this.mixer) return;
    const period = this.frames / this.fps;
    const local = seconds % period;
    this.mixer.setTime(Math.min(local, this.duration * (1 - 1e-6)));
    this.dirty = true;
  }

  draw(renderer) {
    const w = Math.max(1, Math.round(this.canvas.clientWidth * window.devicePixelRatio));
    const h = Math.max(1, Math.round(this.canvas.clientHeight * window.devicePixelRatio));
    if (this.canvas.width !== w || this.canvas.height !== h) {
      this.canvas.width = w;
      this.canvas.height = h;
    }
    const size = renderer.getDrawingBufferSize(new Vector2());
    if (size.x !== w || size.y !== h) renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    renderer.render(this.scene, this.camera);
    this.context.drawImage(renderer.domElement, 0, 0);
    this.dirty = false;
  }

  fail(message) {
    this.figure.classList.add('failed');
    const note = document.createElement('p');
    note.className = 'cell-error';
    note.textContent = message;
    this.figure.appendChild(note);
  }
}
