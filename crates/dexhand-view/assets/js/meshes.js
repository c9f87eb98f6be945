"use strict";
// The model's mesh files: read from the page (an export embeds them, base64) or fetched from
// the viewer's server (`mesh/N`), parsed once by three.js's loaders (STL, COLLADA, OBJ), and
// cloned for each visual part that uses them.
//
// Vertex data is taken in the link's frame as the model file gives it: a COLLADA file's
// <up_axis> is ignored (ColladaLoader turns a Z_UP scene to Y-up; robot description tools
// read the vertices as they are), its <unit> is kept.

class MeshLibrary {
  // `list`: the page's mesh list [{name, format, url, bytes}]; `embedded`: null (fetch) or
  // an array index-aligned with it of {base64} or null.
  constructor(list, embedded) {
    this.list = list || [];
    this.embedded = embedded;
    this.templates = new Map();
    this.failed = [];
    this.total = 0;
    this.status = {};
  }

  // The bytes of mesh i as an ArrayBuffer.
  async bytes(i) {
    if (this.embedded) {
      const e = this.embedded[i];
      if (!e) throw new Error("not embedded");
      const text = atob(e.base64);
      const out = new Uint8Array(text.length);
      for (let k = 0; k < text.length; k++) out[k] = text.charCodeAt(k);
      return out.buffer;
    }
    const res = await fetch(this.list[i].url);
    if (!res.ok) throw new Error(`HTTP ${res.status}`);
    return res.arrayBuffer();
  }

  // A three.js object for the file's content.
  parse(format, buffer) {
    const text = () => new TextDecoder().decode(buffer);
    if (format === "stl") {
      const geometry = new THREE.STLLoader().parse(buffer);
      geometry.computeVertexNormals();
      return new THREE.Mesh(geometry, new THREE.MeshStandardMaterial());
    }
    if (format === "obj") return new THREE.OBJLoader().parse(text());
    if (format === "dae") {
      const result = new THREE.ColladaLoader().parse(text(), "");
      if (!result || !result.scene) throw new Error("not a COLLADA file");
      result.scene.rotation.set(0, 0, 0);
      result.scene.updateMatrix();
      return result.scene;
    }
    throw new Error(`format ${format}`);
  }

  // Loads meshes `indices` (a Set); resolves once each has loaded or failed.
  async load(indices) {
    this.total = indices.size;
    const start = performance.now();
    await Promise.all(
      Array.from(indices).map(async (i) => {
        try {
          const info = this.list[i];
          this.status[i] = "reading";
          const buffer = await this.bytes(i);
          this.status[i] = "parsing";
          const object = this.parse(info.format, buffer);
          this.status[i] = "loaded";
          // the file's own colour, as a fallback for parts without one
          object.traverse((o) => {
            if (o.isMesh && !o.userData.fileColor) {
              const m = Array.isArray(o.material) ? o.material[0] : o.material;
              // (userData is copied as JSON by clone(): keep numbers)
              o.userData.fileColor = m && m.color ? m.color.toArray() : null;
            }
          });
          this.templates.set(i, object);
        } catch (e) {
          this.status[i] = "failed";
          this.failed.push({ mesh: i, name: (this.list[i] || {}).name, error: String(e) });
        }
      }),
    );
    this.seconds = (performance.now() - start) / 1000;
  }

  loaded() {
    return this.templates.size;
  }

  // A copy of mesh i sharing its geometry (null when it did not load).
  instance(i) {
    const t = this.templates.get(i);
    return t ? t.clone(true) : null;
  }
}

// The mesh indices that `visuals` (the page's per-model visuals, nulls allowed) use.
function usedMeshes(visuals) {
  const used = new Set();
  for (const v of visuals || []) {
    if (!v) continue;
    for (const p of v.parts) if (p.shape.kind === "mesh") used.add(p.shape.mesh);
  }
  return used;
}
