// The page-JS ScriptEngine's JavaScript half (script_page.cpp is the C++ half), linked into the
// emscripten module with --pre-js, so it runs inside the module's closure (Module, UTF8ToString,
// stringToUTF8, lengthBytesUTF8 are the module's). Each Script runs in the page's own engine:
//
//   new Function('__scope', 'with (__scope) { return function () { PRELUDE CODE TAIL }; }')
//
// called with a Proxy of the Script's own globals object as __scope. The script's own var and
// function declarations are locals of the inner function (one closure per Script, none on the
// page's window); every other name goes through the Proxy: the Script's fields and eventOuts,
// the prelude's SF and MF types, Browser and print are the globals object's; ECMAScript's
// built-ins (Math, Number, ...: BUILTIN) come from the page's global; any other name (window
// and document too) is the Script's own global (an assignment stores it there, a read of one
// never assigned throws ReferenceError, as an undefined global does). An eventOut's setter
// converts the value to the field's type and marks it sent, as the Duktape engine's does.
//
// Not a sandbox: the page's engine cannot be pre-empted (no CPU limit: an endless loop hangs the
// page), has no memory limit of ours, and a script reaches the page's global all the same (e.g.
// through Function("return this")), so it has the page's powers. The element's scripts
// attribute chooses Duktape in the module for worlds not trusted as much as the page itself.
//
// Values cross as JSON (the C++ half parses it with nlohmann-json): SF numbers, booleans and
// strings as they are, vectors, colours and rotations as arrays of numbers, SFImage as
// [w, h, comp, [pixels]], MF types as arrays of their SF form, SFNode as a handle number (from
// C++: [handle, typeName]) that the C++ half maps to vrml::Node*.
//
// Calls from C++ return a reply malloc'd here (the caller frees it): load's is JSON,
//   {"ok":true,"emit":[],"ep":bool} or {"ok":false,"message":M,"line":L}; call's is shorter
//   (callReply), as every event takes that path.
// Calls into C++ go through Module._hanim_page_host(id, request) (script_page.cpp).
Module.hanimPage = (function () {
  "use strict";
  var scripts = {};  // id -> the Script's state
  var NODE = typeof Symbol === "function" ? Symbol("hanim node") : "__hanimNode";
  var IDENT = /^[A-Za-z_$][A-Za-z0-9_$]*$/;
  // The ECMAScript built-ins a script sees from the page's global, as it sees Duktape's; every
  // other name (window, document, name, status ...) is the Script's own, so an implicit global
  // of a script's never touches the page's. (A naming rule, not a sandbox: see the top.)
  var BUILTIN = Object.create(null);
  ("Object Function Array Number String Boolean Symbol Date RegExp Math JSON Error EvalError " +
   "RangeError ReferenceError SyntaxError TypeError URIError Map Set WeakMap WeakSet Proxy " +
   "Reflect Promise ArrayBuffer DataView Int8Array Uint8Array Uint8ClampedArray Int16Array " +
   "Uint16Array Int32Array Uint32Array Float32Array Float64Array parseInt parseFloat isNaN " +
   "isFinite decodeURI decodeURIComponent encodeURI encodeURIComponent escape unescape eval " +
   "NaN Infinity undefined").split(" ").forEach(function (n) { BUILTIN[n] = true; });
  // Built-ins left to the page's global (not made variables: see load).
  var FIXED = { NaN: true, Infinity: true, undefined: true, eval: true };
  var PRELUDE_NAMES = ("SFVec2f SFVec3f SFColor SFRotation SFImage SFNode MFFloat MFTime MFInt32 " +
                       "MFString MFNode MFVec2f MFVec3f MFColor MFRotation Browser print")
    .split(" ");
  var VEC = {
    SFVec2f: ["x", "y"], SFVec3f: ["x", "y", "z"], SFColor: ["r", "g", "b"],
    SFRotation: ["x", "y", "z", "angle"],
  };

  function reply(value) {
    var s = JSON.stringify(value);
    var n = lengthBytesUTF8(s) + 1;
    var p = Module["_malloc"](n);
    stringToUTF8(s, p, n);
    return p;
  }

  // A request to the C++ half; its JSON reply.
  function host(st, request) {
    var s = JSON.stringify(request);
    var n = lengthBytesUTF8(s) + 1;
    var p = Module["_malloc"](n);
    stringToUTF8(s, p, n);
    var r;
    try {
      r = UTF8ToString(Module["_hanim_page_host"](st.id, p));
    } finally {
      Module["_free"](p);
    }
    return JSON.parse(r);
  }

  function fin(d) { return d === d ? d : 0; }  // NaN (a missing component) is stored as 0
  function single(t) { return t.charAt(0) === "M" ? "S" + t.substring(1) : t; }

  // The JSON form of the JS value `v` as VRML type `t`: ECMAScript's coercions, as the Duktape
  // engine's read_one does them.
  function encode(t, v) {
    var isObj = v !== null && (typeof v === "object" || typeof v === "function");
    switch (t) {
      case "SFBool": return !!v;
      case "SFInt32": return v | 0;
      case "SFFloat": return fin(Math.fround(Number(v)));
      case "SFTime": return fin(Number(v));
      case "SFString": return String(v);
      case "SFNode": return isObj && typeof v[NODE] === "number" ? v[NODE] : 0;
      case "SFImage": {
        if (!isObj) return [0, 0, 0, []];
        var px = [], a = v.array, n = a && typeof a === "object" ? a.length : 0;
        for (var i = 0; i < n; ++i) px.push(Number(a[i]) | 0);
        return [Number(v.x) | 0, Number(v.y) | 0, Number(v.comp) | 0, px];
      }
    }
    var names = VEC[t];
    if (names) {
      var out = [];
      var named = isObj && names[0] in v;
      for (var k = 0; k < names.length; ++k)
        out.push(isObj ? fin(Math.fround(Number(named ? v[names[k]] : v[k]))) : 0);
      return out;
    }
    // An MF type: each element as its SF type; a single value stands for a list of one.
    var e = single(t), list = [];
    if (isObj && typeof v !== "function" && (Array.isArray(v) || "length" in v)) {
      for (var j = 0; j < v.length; ++j) list.push(encode(e, v[j]));
    } else if (v !== null && v !== undefined) {
      list.push(encode(e, v));
    }
    return list;
  }

  // The prelude's object for the JSON form `p` of type `t`.
  function decode(st, t, p) {
    var g = st.g;
    if (t === "SFNode") return p ? wrap(st, p[0], p[1]) : null;
    if (t === "SFImage") return new g.SFImage(p[0], p[1], p[2], p[3]);
    if (VEC[t]) return new g[t](p[0], p[1], p[2], p[3]);
    if (t.charAt(0) === "M") {
      var e = single(t), a = [];
      for (var i = 0; i < p.length; ++i) a.push(decode(st, e, p[i]));
      return new g[t](a);
    }
    return p;
  }

  // One Proxy per node and Script (so the same node is the same object, and == works).
  function wrap(st, handle, typeName) {
    var w = st.nodes[handle];
    if (w) return w;
    var target = { typeName: typeName };
    target[NODE] = handle;
    w = st.wrapNode(target);
    st.nodes[handle] = w;
    return w;
  }

  function check(r, Kind) {
    if (r.error !== undefined) throw new Kind(r.error);
    return r;
  }

  function handleOf(v, i) {
    var h = encode("SFNode", v);
    if (!h) throw new TypeError("argument " + i + " is not an SFNode");
    return h;
  }

  function makeBrowser(st) {
    return {
      getName: function () { return "hanim-view"; },
      getVersion: function () { return host(st, { op: "version" }).v; },
      getCurrentTime: function () { return host(st, { op: "now" }).v; },
      getCurrentSpeed: function () { return host(st, { op: "speed" }).v; },
      getCurrentFrameRate: function () { return host(st, { op: "frameRate" }).v; },
      getWorldURL: function () { return host(st, { op: "worldURL" }).v; },
      setDescription: function (s) { host(st, { op: "setDescription", s: String(s) }); },
      print: function (s) { host(st, { op: "print", s: String(s) }); },
      // X3D's ECMAScript binding, which VRML97 worlds written for Xj3D call.
      println: function (s) { host(st, { op: "print", s: String(s) }); },
      addRoute: function (a, b, c, d) { route(st, true, a, b, c, d); },
      deleteRoute: function (a, b, c, d) { route(st, false, a, b, c, d); },
      createVrmlFromString: function (text) {
        var r = check(host(st, { op: "create", s: String(text) }), SyntaxError);
        return decode(st, "MFNode", r.v);
      },
      loadURL: function (urls, params) {
        host(st, { op: "loadURL", urls: encode("MFString", urls),
                   params: encode("MFString", params) });
      },
    };
  }

  function route(st, add, from, out, to, inn) {
    check(host(st, { op: add ? "addRoute" : "deleteRoute", from: handleOf(from, 1),
                     out: String(out), to: handleOf(to, 3), "in": String(inn) }), Error);
  }

  // The scope Proxy's traps (see the top of this file).
  function scopeTraps(st) {
    return {
      has: function (t, k) {
        if (typeof k !== "string" || k === "__hanimG") return false;
        return st.probing || k in t || !BUILTIN[k];
      },
      get: function (t, k) {
        if (typeof k !== "string") return undefined;  // Symbol.unscopables
        var o = st.outs[k];
        if (o) return o.value;
        if (k in t || st.probing) return t[k];
        throw new ReferenceError(k + " is not defined");
      },
      set: function (t, k, v) {
        var o = st.outs[k];
        if (o) {  // stored as its type's object, so a later v[0] = ... edits a vector
          o.value = decode(st, o.type, encode(o.type, v));
          o.assigned = true;
        } else {
          t[k] = v;
        }
        return true;
      },
    };
  }

  // Each eventOut assigned in this call, or changed in place (translation_out[0] = 1).
  function collect(st) {
    var out = [];
    for (var i = 0; i < st.outList.length; ++i) {
      var o = st.outList[i];
      if (!o.assigned && !o.object) continue;
      var p = encode(o.type, o.value), s = JSON.stringify(p);
      if (o.assigned || s !== o.last) {
        o.last = s;
        out.push([o.field, p]);
      }
      o.assigned = false;
    }
    return out;
  }

  // The script's line of an error, from the stack of the page's engine ("hanim-script-ID.js:L:C",
  // the sourceURL its code is given); 0 when it is not in the script's own code.
  function lineOf(st, e) {
    var stack = e && typeof e.stack === "string" ? e.stack.split("\n") : [];
    var at = new RegExp("hanim-script-" + st.id + "\\.js:(\\d+):\\d+\\)?\\s*$");
    for (var i = 0; i < stack.length; ++i) {
      var m = at.exec(stack[i]);
      if (!m) continue;
      var line = Number(m[1]) - st.lineOffset;
      if (line >= 1 && line <= st.codeLines) return line;
    }
    return 0;
  }

  function failure(st, e) {
    var message;
    try {
      message = String(e);
    } catch (x) {
      message = "an exception that cannot be shown";
    }
    return reply({ ok: false, message: message, line: st ? lineOf(st, e) : 0 });
  }

  // A call's reply, kept short on the path every event takes: 0 (no string) when it succeeded
  // and sent nothing; "O" and a line "FIELD\tVALUE" per eventOut sent; "E" and the failure's
  // JSON.
  function callReply(st, body) {
    try {
      body();
      var emit = collect(st);
      if (!emit.length) return 0;
      var s = "O";
      for (var i = 0; i < emit.length; ++i)
        s += emit[i][0] + "\t" + JSON.stringify(emit[i][1]) + "\n";
      var n = lengthBytesUTF8(s) + 1;
      var p = Module["_malloc"](n);
      stringToUTF8(s, p, n);
      return p;
    } catch (e) {
      for (var j = 0; j < st.outList.length; ++j) st.outList[j].assigned = false;
      return errorReply(st, e);
    }
  }

  function errorReply(st, e) {
    var f = failure(st, e), text = "E" + UTF8ToString(f);
    Module["_free"](f);
    var n = lengthBytesUTF8(text) + 1;
    var p = Module["_malloc"](n);
    stringToUTF8(text, p, n);
    return p;
  }

  return {
    // decl: {fields: [[name, type, value]], outs: [[field, name, type, object, default]],
    // ins: [eventIn names]}
    load: function (id, prelude, code, name, declJson) {
      var st = { id: id, nodes: {}, outs: Object.create(null), outList: [], probing: false };
      scripts[id] = st;
      try {
        var decl = JSON.parse(declJson);
        var g = Object.create(null);
        st.g = g;
        var names = ["initialize", "shutdown", "eventsProcessed"].concat(decl.ins);
        var cases = "";
        for (var i = 0; i < names.length; ++i)
          if (IDENT.test(names[i]))
            cases += "case " + JSON.stringify(names[i]) + ": return typeof " + names[i] +
                     " === 'function' ? " + names[i] + " : undefined;\n";
        // The built-ins, the prelude's types, Browser and print as variables of a function
        // between the with and the script (unless the Script has a field of that name), so the
        // script's uses of them resolve statically, not through the Proxy (a loop calling
        // Math.sin would take a Proxy trap each time: most of its time).
        var own = Object.create(null);
        decl.fields.forEach(function (d) { own[d[0]] = true; });
        decl.outs.forEach(function (d) { own[d[1]] = true; });
        var fromPage = [], fromPrelude = [];
        Object.keys(BUILTIN).forEach(function (n) { if (!own[n] && !FIXED[n]) fromPage.push(n); });
        PRELUDE_NAMES.forEach(function (n) { if (!own[n]) fromPrelude.push(n); });
        var statics = fromPage.map(function (n) { return n + " = __hanimG." + n; })
          .concat(fromPrelude);
        var head = "with (__scope) { return (function () { var " + statics.join(", ") +
                   "; return function () {\n" + prelude + "\n";
        var assign = fromPrelude.map(function (n) { return n + " = this." + n + "; "; }).join("");
        var body = head + assign + code + "\n;return function (__n) { switch (__n) {\n" +
                   cases + "} };\n}; })(); }\n//# sourceURL=hanim-script-" + id + ".js";
        // V8 puts "function anonymous(__scope,__hanimG\n) {\n" before the body: two lines.
        st.lineOffset = head.split("\n").length - 1 + 2;
        st.codeLines = code.split("\n").length;
        var outer = new Function("__scope", "__hanimG", body);
        var scope = new Proxy(g, scopeTraps(st));
        g.Browser = makeBrowser(st);
        g.print = g.Browser.print;
        var inner = outer(scope, globalThis);
        var finder;
        st.lookup = function (n) {
          st.probing = true;
          try {
            var f = finder(n);
            if (f === undefined && typeof g[n] === "function") f = g[n];
            return f;
          } finally {
            st.probing = false;
          }
        };
        for (var f = 0; f < decl.outs.length; ++f) {
          var o = decl.outs[f];
          st.outs[o[1]] = st.outList[f] = { field: o[0], type: o[2], object: o[3],
                                            start: o[4], value: undefined, assigned: false,
                                            last: "" };
        }
        // The prelude runs first in the inner function: the SF and MF types exist when the
        // fields' values are made, which the script's top-level code then sees.
        var preludeDone = false;
        Object.defineProperty(g, "__makeNodeWrapper", {
          configurable: true,
          set: function (make) {
            st.wrapNode = make(
              function (t, k) {
                var r = check(host(st, { op: "read", node: t[NODE], member: k }), Error);
                return r.t === undefined ? undefined : decode(st, r.t, r.v);
              },
              function (t, k, v) {
                var r = check(host(st, { op: "type", node: t[NODE], member: k }), TypeError);
                check(host(st, { op: "write", node: t[NODE], member: k,
                                 v: encode(r.t, v) }), Error);
              });
            delete g.__makeNodeWrapper;
            preludeDone = true;
            for (var a = 0; a < decl.fields.length; ++a)
              g[decl.fields[a][0]] = decode(st, decl.fields[a][1], decl.fields[a][2]);
            for (var b = 0; b < st.outList.length; ++b) {
              var ob = st.outList[b];
              ob.value = decode(st, ob.type, ob.start);
              ob.last = JSON.stringify(ob.start);
            }
          },
        });
        finder = inner.call(g);
        if (!preludeDone) throw new Error("the prelude did not run");
        // The load's own assignments (top-level code) are not events: they set the start values.
        collect(st);
        return reply({ ok: true, emit: [], ep: st.lookup("eventsProcessed") !== undefined });
      } catch (e) {
        delete scripts[id];
        return failure(st.lineOffset ? st : null, e);
      }
    },

    // fn's function (an eventIn's, initialize, ...) with (value of `type`, t) for an event, (t)
    // otherwise (type ""); a script without it ignores the call. Replies as callReply says.
    call: function (id, fn, type, valueJson, t) {
      var st = scripts[id];
      if (!st) return errorReply(null, new Error("the script is not running"));
      return callReply(st, function () {
        var f = st.lookup(fn);
        if (f === undefined) return;
        if (type) f.call(st.g, decode(st, type, JSON.parse(valueJson)), t);
        else f.call(st.g, t);
      });
    },

    drop: function (id) {
      delete scripts[id];
    },
  };
})();
