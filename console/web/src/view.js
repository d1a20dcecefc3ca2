// The 3D view of the cell: the fused cloud, the obstacle polyhedra, the support surfaces (the
// ones the operator clicks), the robot from its collision shapes, the object and the target.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

THREE.Object3D.DEFAULT_UP.set(0, 0, 1);  // the robot's WAIST frame: z up, x forward

function meshGeometry(mesh) {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(mesh.positions, 3));
  g.setIndex(mesh.indices);
  g.computeVertexNormals();
  return g;
}

// [x y z qx qy qz qw] (starting at offset) onto an object.
export function applyPose(object, pose, offset = 0) {
  object.position.set(pose[offset], pose[offset + 1], pose[offset + 2]);
  object.quaternion.set(pose[offset + 3], pose[offset + 4], pose[offset + 5], pose[offset + 6]);
}

// The GPU buffers of what is taken out of the view: a re-perceived cell replaces all of it.
function dispose(object) {
  object.traverse((o) => {
    if (o.geometry) o.geometry.dispose();
    for (const m of [].concat(o.material || [])) m.dispose();
  });
}

function shapeMesh(shape, material) {
  let geometry;
  // three's cylinders and capsules stand along y; ours along z.
  const alongZ = (g) => g.rotateX(Math.PI / 2);
  switch (shape.type) {
    case 'box': geometry = new THREE.BoxGeometry(...shape.size); break;
    case 'sphere': geometry = new THREE.SphereGeometry(shape.radius, 16, 12); break;
    case 'cylinder': geometry = alongZ(new THREE.CylinderGeometry(shape.radius, shape.radius, shape.length, 20)); break;
    case 'capsule': geometry = alongZ(new THREE.CapsuleGeometry(shape.radius, shape.length, 6, 16)); break;
    case 'mesh': geometry = meshGeometry(shape.mesh); break;
    default: return null;
  }
  const m = new THREE.Mesh(geometry, material);
  applyPose(m, shape.pose);
  return m;
}

export class CellView {
  constructor(canvas) {
    this.canvas = canvas;
    // No multisampling: a machine without a GPU renders in software (SwiftShader), where it
    // costs more than the whole page's load.
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: false });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0xdfe5ec);
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.02, 20);
    // Across the table from the robot, looking at it and down onto the table.
    this.camera.position.set(2.0, -0.75, 1.05);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.target.set(0.25, 0, 0.0);
    this.controls.update();
    this.controls.addEventListener('change', () => this.render());
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8090a0, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.4);
    sun.position.set(1, -1, 2);
    this.scene.add(sun);
    this.cell = new THREE.Group();
    this.robot = new THREE.Group();
    this.scene.add(this.cell, this.robot);
    this.surfaces = [];
    this.objects = [];
    this.links = [];
    this.raycaster = new THREE.Raycaster();
    new ResizeObserver(() => this.resize()).observe(canvas);
    this.resize();
  }

  resize() {
    const w = this.canvas.clientWidth, h = this.canvas.clientHeight;
    if (!w || !h) return;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    if (this.cloud) this.render();
  }

  // Draws once at the next animation frame, however many changes ask for it before then.
  render() {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame(() => {
      this.pending = false;
      this.renderer.render(this.scene, this.camera);
      this.drawn = (this.drawn || 0) + 1;
    });
  }

  clearCell() {
    for (const c of [...this.cell.children]) {
      this.cell.remove(c);
      dispose(c);
    }
    this.surfaces = [];
    this.objects = [];
    this.object = this.targetGhost = this.marker = null;
  }

  setCell(scene, cloudBytes) {
    this.clearCell();
    // The cloud, coloured by height.
    const points = new Float32Array(cloudBytes);
    const colours = new Float32Array(points.length);
    let lo = Infinity, hi = -Infinity;
    for (let i = 2; i < points.length; i += 3) { lo = Math.min(lo, points[i]); hi = Math.max(hi, points[i]); }
    const c = new THREE.Color();
    for (let i = 0; i < points.length; i += 3) {
      c.setHSL(0.62 - 0.62 * (points[i + 2] - lo) / Math.max(hi - lo, 1e-6), 0.7, 0.45);
      colours.set([c.r, c.g, c.b], i);
    }
    const cloud = new THREE.BufferGeometry();
    cloud.setAttribute('position', new THREE.BufferAttribute(points, 3));
    cloud.setAttribute('color', new THREE.BufferAttribute(colours, 3));
    this.cloud = new THREE.Points(cloud, new THREE.PointsMaterial({ size: 0.004, vertexColors: true }));
    this.cell.add(this.cloud);

    // Few kinds of material (points, Lambert, lines): each is a shader program to compile, and
    // without a GPU (SwiftShader) the first compile of each is what the page's load waits for.
    const obstacleMaterial = new THREE.MeshLambertMaterial({ color: 0x8a96a8, transparent: true, opacity: 0.35, depthWrite: false,
      side: THREE.DoubleSide });
    const edgeMaterial = new THREE.LineBasicMaterial({ color: 0x4a5566, transparent: true, opacity: 0.6 });
    // The space no camera saw (kind "unknown"): a faint grey haze of its cells, no edges (a few
    // hundred boxes), an obstacle all the same.
    const unknownMaterial = new THREE.MeshLambertMaterial({ color: 0xb4b4b4, transparent: true, opacity: 0.12, depthWrite: false,
      side: THREE.DoubleSide });
    for (const o of scene.obstacles) {
      const g = meshGeometry(o.mesh);
      const unknown = o.kind === 'unknown';
      const m = new THREE.Mesh(g, unknown ? unknownMaterial : obstacleMaterial);
      m.userData = { obstacle: o.id };
      this.cell.add(m);
      if (!unknown) this.cell.add(new THREE.LineSegments(new THREE.EdgesGeometry(g, 20), edgeMaterial));
    }
    // The objects perceived, each in a colour of its own (the report's pictures use the same), over
    // the grey of the obstacles they also are.
    const objectColours = [0xe29420, 0x3e76d6, 0x9450c4, 0x20a0aa, 0xc4aa28];
    (scene.objects || []).forEach((o, k) => {
      const m = new THREE.Mesh(meshGeometry(o.mesh), new THREE.MeshLambertMaterial({ color: objectColours[k % objectColours.length],
        transparent: true, opacity: 0.8, polygonOffset: true, polygonOffsetFactor: -1 }));
      m.userData = { object: o.id };
      this.objects.push(m);
      this.cell.add(m);
    });
    const surfaceMaterial = new THREE.MeshLambertMaterial({ color: 0x35b05a, transparent: true, opacity: 0.55, side: THREE.DoubleSide,
      depthWrite: false });
    for (const s of scene.support_surfaces) {
      const shape = new THREE.Shape(s.polygon.map((p) => new THREE.Vector2(p[0], p[1])));
      const m = new THREE.Mesh(new THREE.ShapeGeometry(shape), surfaceMaterial);
      m.position.z = s.height + 0.002;  // just above the slab, so that it is what a click hits
      m.userData = { surface: s.id, height: s.height };
      this.surfaces.push(m);
      this.cell.add(m);
    }
    const objectGeometry = meshGeometry(scene.object.mesh);
    this.object = new THREE.Mesh(objectGeometry, new THREE.MeshLambertMaterial({ color: 0xd0342c }));
    applyPose(this.object, scene.object.pose);
    this.targetGhost = new THREE.Mesh(objectGeometry, new THREE.MeshLambertMaterial({ color: 0xd0342c, transparent: true,
      opacity: 0.3, depthWrite: false }));
    this.targetGhost.visible = false;
    // The target: a cone on the clicked point, and a bar along the yaw (hidden for any yaw).
    const markerMaterial = new THREE.MeshLambertMaterial({ color: 0xf2a900 });
    this.marker = new THREE.Group();
    this.marker.add(new THREE.Mesh(new THREE.CylinderGeometry(0.012, 0.0, 0.04, 16).rotateX(Math.PI / 2).translate(0, 0, 0.02), markerMaterial));
    this.yawArrow = new THREE.Mesh(new THREE.BoxGeometry(0.08, 0.006, 0.004).translate(0.04, 0, 0.003), markerMaterial);
    this.marker.add(this.yawArrow);
    this.marker.visible = false;
    this.cell.add(this.object, this.targetGhost, this.marker);
    this.render();
  }

  setRobot(robot) {
    for (const c of [...this.robot.children]) {
      this.robot.remove(c);
      dispose(c);
    }
    const material = new THREE.MeshLambertMaterial({ color: 0xc9d2de });
    this.links = robot.links.map((link) => {
      const g = new THREE.Group();
      g.name = link.name;
      for (const s of link.shapes) {
        const m = shapeMesh(s, material);
        if (m) g.add(m);
      }
      this.robot.add(g);
      return g;
    });
    this.setRobotPose(robot.rest);
  }

  // Link poses flattened, 7 numbers a link, in the robot view's order.
  setRobotPose(poses) {
    this.links.forEach((g, i) => applyPose(g, poses, 7 * i));
    this.robotPose = poses;
    this.render();
  }

  setObjectPose(pose) {
    if (!this.object) return;
    applyPose(this.object, pose);
    this.render();
  }

  showTarget(point, yawDeg) {
    this.marker.visible = true;
    this.marker.position.set(point.x, point.y, point.z);
    this.yawArrow.visible = yawDeg !== null;
    if (yawDeg !== null) this.yawArrow.rotation.set(0, 0, yawDeg * Math.PI / 180);
    this.render();
  }

  showTargetPlacement(pose) {
    if (!this.targetGhost) return;
    this.targetGhost.visible = !!pose;
    if (pose) applyPose(this.targetGhost, pose);
    this.render();
  }

  // The support surface under a click: {surface, point} or null.
  pick(clientX, clientY) {
    const r = this.canvas.getBoundingClientRect();
    const ndc = new THREE.Vector2(((clientX - r.left) / r.width) * 2 - 1, -((clientY - r.top) / r.height) * 2 + 1);
    this.raycaster.setFromCamera(ndc, this.camera);
    // The nearest of a perceived object and a surface: a click on an object picks it to move.
    const hit = this.raycaster.intersectObjects([...this.objects, ...this.surfaces], false)[0];
    if (!hit) return null;
    if (hit.object.userData.object) return { object: hit.object.userData.object, point: hit.point };
    return { surface: hit.object.userData.surface, point: hit.point };
  }

  // The view drawn now and read back: {width, height, data} with data RGBA rows, the bottom row
  // first (for tests and tools: the canvas itself keeps no drawing once it is on the screen).
  pixels() {
    this.renderer.render(this.scene, this.camera);
    const gl = this.renderer.getContext();
    const width = gl.drawingBufferWidth, height = gl.drawingBufferHeight;
    const data = new Uint8Array(width * height * 4);
    gl.readPixels(0, 0, width, height, gl.RGBA, gl.UNSIGNED_BYTE, data);
    return { width, height, data };
  }

  // Where a world point appears on the page (for tests and tools).
  toScreen(x, y, z) {
    const v = new THREE.Vector3(x, y, z).project(this.camera);
    const r = this.canvas.getBoundingClientRect();
    return { x: r.left + (v.x + 1) / 2 * r.width, y: r.top + (1 - v.y) / 2 * r.height };
  }
}
