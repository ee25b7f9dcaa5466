// The VRML97 ECMAScript field objects (ISO/IEC 14772-1 Annex C.6), run in every Script's heap
// before its own code. Written for Duktape 2.7 (ES5.1 with a few ES2015 parts: no classes).
// The host converts between these and VRML values by component index (v[0], v[1], ...).
var TRUE = true, FALSE = false;

(function (g) {
  function num(v) { return v === undefined ? 0 : Number(v); }
  function indexed(proto, names) {
    names.forEach(function (n, i) {
      Object.defineProperty(proto, String(i), {
        get: function () { return this[n]; },
        set: function (v) { this[n] = Number(v); },
      });
    });
  }
  function fixed(n) { return Number(n).toString(); }

  function SFVec2f(x, y) {
    if (!(this instanceof SFVec2f)) return new SFVec2f(x, y);
    this.x = num(x); this.y = num(y);
  }
  indexed(SFVec2f.prototype, ['x', 'y']);
  SFVec2f.prototype.add = function (v) { return new SFVec2f(this.x + v.x, this.y + v.y); };
  SFVec2f.prototype.subtract = function (v) { return new SFVec2f(this.x - v.x, this.y - v.y); };
  SFVec2f.prototype.multiply = function (s) { return new SFVec2f(this.x * s, this.y * s); };
  SFVec2f.prototype.divide = function (s) { return new SFVec2f(this.x / s, this.y / s); };
  SFVec2f.prototype.dot = function (v) { return this.x * v.x + this.y * v.y; };
  SFVec2f.prototype.length = function () { return Math.sqrt(this.dot(this)); };
  SFVec2f.prototype.negate = function () { return new SFVec2f(-this.x, -this.y); };
  SFVec2f.prototype.normalize = function () {
    var l = this.length();
    return l > 0 ? this.divide(l) : new SFVec2f(0, 0);
  };
  SFVec2f.prototype.toString = function () { return fixed(this.x) + ' ' + fixed(this.y); };

  function SFVec3f(x, y, z) {
    if (!(this instanceof SFVec3f)) return new SFVec3f(x, y, z);
    this.x = num(x); this.y = num(y); this.z = num(z);
  }
  indexed(SFVec3f.prototype, ['x', 'y', 'z']);
  SFVec3f.prototype.add = function (v) {
    return new SFVec3f(this.x + v.x, this.y + v.y, this.z + v.z);
  };
  SFVec3f.prototype.subtract = function (v) {
    return new SFVec3f(this.x - v.x, this.y - v.y, this.z - v.z);
  };
  SFVec3f.prototype.multiply = function (s) {
    return new SFVec3f(this.x * s, this.y * s, this.z * s);
  };
  SFVec3f.prototype.divide = function (s) {
    return new SFVec3f(this.x / s, this.y / s, this.z / s);
  };
  SFVec3f.prototype.dot = function (v) { return this.x * v.x + this.y * v.y + this.z * v.z; };
  SFVec3f.prototype.cross = function (v) {
    return new SFVec3f(this.y * v.z - this.z * v.y, this.z * v.x - this.x * v.z,
                       this.x * v.y - this.y * v.x);
  };
  SFVec3f.prototype.length = function () { return Math.sqrt(this.dot(this)); };
  SFVec3f.prototype.negate = function () { return new SFVec3f(-this.x, -this.y, -this.z); };
  SFVec3f.prototype.normalize = function () {
    var l = this.length();
    return l > 0 ? this.divide(l) : new SFVec3f(0, 0, 0);
  };
  SFVec3f.prototype.toString = function () {
    return fixed(this.x) + ' ' + fixed(this.y) + ' ' + fixed(this.z);
  };

  function SFColor(r, g, b) {
    if (!(this instanceof SFColor)) return new SFColor(r, g, b);
    this.r = num(r); this.g = num(g); this.b = num(b);
  }
  indexed(SFColor.prototype, ['r', 'g', 'b']);
  // HSV with h in [0, 360), s and v in [0, 1], as C.6.3 leaves the ranges to the usual ones.
  SFColor.prototype.setHSV = function (h, s, v) {
    h = ((Number(h) % 360) + 360) % 360 / 60;
    var i = Math.floor(h), f = h - i, p = v * (1 - s), q = v * (1 - s * f),
        t = v * (1 - s * (1 - f));
    var rgb = [[v, t, p], [q, v, p], [p, v, t], [p, q, v], [t, p, v], [v, p, q]][i];
    this.r = rgb[0]; this.g = rgb[1]; this.b = rgb[2];
  };
  SFColor.prototype.getHSV = function () {
    var mx = Math.max(this.r, this.g, this.b), mn = Math.min(this.r, this.g, this.b),
        d = mx - mn, h = 0;
    if (d > 0) {
      if (mx === this.r) h = 60 * (((this.g - this.b) / d) % 6);
      else if (mx === this.g) h = 60 * ((this.b - this.r) / d + 2);
      else h = 60 * ((this.r - this.g) / d + 4);
    }
    if (h < 0) h += 360;
    return [h, mx > 0 ? d / mx : 0, mx];
  };
  SFColor.prototype.toString = function () {
    return fixed(this.r) + ' ' + fixed(this.g) + ' ' + fixed(this.b);
  };

  // Rotations as axis-angle; the arithmetic goes through unit quaternions [w, x, y, z].
  function quat(r) {
    var l = Math.sqrt(r.x * r.x + r.y * r.y + r.z * r.z), h = r.angle / 2,
        s = l > 0 ? Math.sin(h) / l : 0;
    return [Math.cos(h), r.x * s, r.y * s, r.z * s];
  }
  function fromQuat(q) {
    var w = Math.max(-1, Math.min(1, q[0])), s = Math.sqrt(1 - w * w);
    if (s < 1e-9) return new SFRotation(0, 0, 1, 0);
    return new SFRotation(q[1] / s, q[2] / s, q[3] / s, 2 * Math.acos(w));
  }
  function qmul(a, b) {
    return [a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
            a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
            a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
            a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]];
  }
  function SFRotation(a, b, c, d) {
    if (!(this instanceof SFRotation)) return new SFRotation(a, b, c, d);
    if (a instanceof SFVec3f && b instanceof SFVec3f) {  // the rotation taking a to b
      var u = a.normalize(), v = b.normalize(), axis = u.cross(v), l = axis.length(),
          dot = Math.max(-1, Math.min(1, u.dot(v)));
      if (l < 1e-9 && dot > 0) {  // parallel: no turn
        this.x = 0; this.y = 0; this.z = 1; this.angle = 0;
      } else if (l < 1e-9) {  // opposite: half a turn about an axis perpendicular to a
        axis = Math.abs(u.x) < 0.9 ? u.cross(new SFVec3f(1, 0, 0)) : u.cross(new SFVec3f(0, 1, 0));
        axis = axis.normalize();
        this.x = axis.x; this.y = axis.y; this.z = axis.z; this.angle = Math.PI;
      } else {
        this.x = axis.x / l; this.y = axis.y / l; this.z = axis.z / l;
        this.angle = Math.acos(dot);
      }
    } else if (a instanceof SFVec3f) {
      this.x = a.x; this.y = a.y; this.z = a.z; this.angle = num(b);
    } else if (a === undefined) {
      this.x = 0; this.y = 0; this.z = 1; this.angle = 0;
    } else {
      this.x = num(a); this.y = num(b); this.z = num(c); this.angle = num(d);
    }
  }
  indexed(SFRotation.prototype, ['x', 'y', 'z', 'angle']);
  SFRotation.prototype.getAxis = function () { return new SFVec3f(this.x, this.y, this.z); };
  SFRotation.prototype.setAxis = function (v) { this.x = v.x; this.y = v.y; this.z = v.z; };
  SFRotation.prototype.inverse = function () {
    return new SFRotation(this.x, this.y, this.z, -this.angle);
  };
  // The product this * r as rotation matrices: r turns a vector first, then this.
  SFRotation.prototype.multiply = function (r) { return fromQuat(qmul(quat(this), quat(r))); };
  SFRotation.prototype.multVec = function (v) {
    var q = quat(this), p = qmul(qmul(q, [0, v.x, v.y, v.z]), [q[0], -q[1], -q[2], -q[3]]);
    return new SFVec3f(p[1], p[2], p[3]);
  };
  SFRotation.prototype.slerp = function (dest, t) {
    var a = quat(this), b = quat(dest), d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
    if (d < 0) { b = [-b[0], -b[1], -b[2], -b[3]]; d = -d; }
    var ka, kb;
    if (d > 0.9995) { ka = 1 - t; kb = t; } else {
      var th = Math.acos(d), s = Math.sin(th);
      ka = Math.sin((1 - t) * th) / s; kb = Math.sin(t * th) / s;
    }
    return fromQuat([ka * a[0] + kb * b[0], ka * a[1] + kb * b[1], ka * a[2] + kb * b[2],
                     ka * a[3] + kb * b[3]]);
  };
  SFRotation.prototype.toString = function () {
    return fixed(this.x) + ' ' + fixed(this.y) + ' ' + fixed(this.z) + ' ' + fixed(this.angle);
  };

  function SFImage(x, y, comp, array) {
    if (!(this instanceof SFImage)) return new SFImage(x, y, comp, array);
    this.x = num(x); this.y = num(y); this.comp = num(comp);
    this.array = array ? new MFInt32(Array.prototype.slice.call(array)) : new MFInt32();
  }
  SFImage.prototype.toString = function () {
    return this.x + ' ' + this.y + ' ' + this.comp + (this.array.length ? ' ' : '') +
           Array.prototype.join.call(this.array, ' ');
  };

  // MF objects are arrays with their own prototype, so length and [i] behave as C.6.8 says;
  // elements given or assigned are converted to the element type.
  function mf(name, convert) {
    function MF() {
      var a = [];
      var args = arguments.length === 1 && Array.isArray(arguments[0]) ? arguments[0] : arguments;
      for (var i = 0; i < args.length; ++i) a.push(convert(args[i]));
      Object.setPrototypeOf(a, MF.prototype);
      return a;
    }
    MF.prototype = Object.create(Array.prototype);
    MF.prototype.constructor = MF;
    MF.prototype.toString = function () {
      return '[' + Array.prototype.map.call(this, function (e) { return String(e); }).join(', ') +
             ']';
    };
    g[name] = MF;
  }
  function copyOf(T) {
    return function (v) { return v instanceof T ? v : new T(v && v[0], v && v[1], v && v[2], v && v[3]); };
  }
  mf('MFFloat', Number);
  mf('MFTime', Number);
  mf('MFInt32', function (v) { return Number(v) | 0; });
  mf('MFString', String);
  mf('MFNode', function (v) { return v; });
  mf('MFVec2f', copyOf(SFVec2f));
  mf('MFVec3f', copyOf(SFVec3f));
  mf('MFColor', copyOf(SFColor));
  mf('MFRotation', copyOf(SFRotation));

  // SFNode(vrmlstring) (C.6.5): the first node of the text.
  function SFNode(text) {
    var nodes = Browser.createVrmlFromString(String(text));
    if (nodes.length < 1) throw new SyntaxError('SFNode: no node in the string');
    return nodes[0];
  }
  g.SFNode = SFNode;

  g.SFVec2f = SFVec2f;
  g.SFVec3f = SFVec3f;
  g.SFColor = SFColor;
  g.SFRotation = SFRotation;
  g.SFImage = SFImage;
})(this);

// Called once by the host with its two natives (then removed from the global object): a node's
// members through a Proxy; keys that are not strings (the host's hidden ones) stay on the target.
this.__makeNodeWrapper = function (get, set) {  // a property, so the host can delete it
  return function (handle) {
    return new Proxy(handle, {
      get: function (t, k) {
        if (typeof k !== 'string' || k === 'typeName') return t[k];
        if (k === 'toString') return function () { return t.typeName + ' { }'; };
        return get(t, k);
      },
      set: function (t, k, v) {
        if (typeof k !== 'string') { t[k] = v; return true; }
        set(t, k, v);
        return true;
      },
    });
  };
};
