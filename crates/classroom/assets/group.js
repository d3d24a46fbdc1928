// The group's page: photo upload with progress, the reading drawn over the photo, the program
// strip with corrections, the map preview, the robot's run followed live, Stop, the verdict.
// Plain JavaScript, no build step; the words come from the server in the group's language.
(function () {
  'use strict';
  var setup = JSON.parse(document.getElementById('setup').textContent);
  var W = setup.words;
  var api = '/api/groups/' + setup.code;
  var SVG = 'http://www.w3.org/2000/svg';
  var current = null;
  var events = null;
  var animation = null;
  var lastFile = null;

  function $(id) { return document.getElementById(id); }
  function say(text) { $('photo-status').textContent = text || ''; }
  function runSay(text) { $('run-status').textContent = text || ''; }
  function svgEl(name, attrs) {
    var el = document.createElementNS(SVG, name);
    Object.keys(attrs || {}).forEach(function (k) { el.setAttribute(k, attrs[k]); });
    return el;
  }
  function post(path, body) {
    var options = { method: 'POST', headers: {} };
    if (body !== undefined) {
      options.headers['Content-Type'] = 'application/json';
      options.body = JSON.stringify(body);
    }
    return fetch(api + path, options).then(function (r) {
      return r.json().then(function (j) { return { status: r.status, body: j }; });
    });
  }

  // --- The photo ---------------------------------------------------------------------------
  var uploadWords = {
    too_large: 'web-too-large', not_photo: 'web-not-photo', no_arrows: 'web-no-arrows',
    sideways: 'web-sideways',
    interrupted: 'web-upload-failed', no_photo: 'web-upload-failed', unreadable: 'web-not-photo',
    busy: 'web-reading'
  };

  function upload(file) {
    lastFile = file;
    var form = new FormData();
    form.append('photo', file);
    var xhr = new XMLHttpRequest();
    var bar = $('upload-progress');
    bar.hidden = false;
    bar.value = 0;
    say(W['web-uploading']);
    xhr.open('POST', api + '/photos');
    xhr.upload.onprogress = function (e) {
      if (e.lengthComputable) { bar.value = Math.round(100 * e.loaded / e.total); }
    };
    xhr.upload.onload = function () { bar.value = 100; say(W['web-reading']); };
    xhr.onerror = function () { bar.hidden = true; say(W['web-upload-failed']); };
    xhr.onload = function () {
      var answer = {};
      try { answer = JSON.parse(xhr.responseText); } catch (e) { answer = {}; }
      if (xhr.status === 200) {
        bar.hidden = true;
        say('');
        loadAttempt(answer.attempt);
      } else if (xhr.status === 503) {
        // The reading queue is full: the page sends the photo again by itself.
        var wait = parseInt(xhr.getResponseHeader('Retry-After') || '2', 10);
        say(W['web-retrying']);
        setTimeout(function () { upload(file); }, Math.max(1, wait) * 1000);
      } else {
        bar.hidden = true;
        say(W[uploadWords[answer.kind] || 'web-upload-failed']);
      }
    };
    xhr.send(form);
  }

  $('photo-input').addEventListener('change', function (e) {
    var file = e.target.files && e.target.files[0];
    if (file) { upload(file); }
    e.target.value = '';
  });

  function loadAttempt(id) {
    return fetch(api + '/attempts/' + id).then(function (r) { return r.json(); }).then(show);
  }

  // --- What was read -----------------------------------------------------------------------
  function correctionAt(attempt, i) {
    var found = null;
    // Positions in the API count from 1; `i` is an index into the symbols.
    (attempt.corrections || []).forEach(function (c) { if (c.position === i + 1) { found = c; } });
    return found;
  }

  function drawBoxes(attempt) {
    var reading = attempt.reading;
    var boxes = $('photo-boxes');
    boxes.innerHTML = '';
    var size = reading.size || [1, 1];
    boxes.setAttribute('viewBox', '0 0 ' + size[0] + ' ' + size[1]);
    var unit = Math.max(size[0], size[1]) / 100;
    (reading.ignored || []).forEach(function (b) {
      boxes.appendChild(svgEl('rect', {
        x: b[0], y: b[1], width: b[2] - b[0], height: b[3] - b[1], fill: 'none',
        stroke: '#888', 'stroke-width': unit * 0.4, 'stroke-dasharray': unit + ' ' + unit
      }));
    });
    // A card that gave no arrow, or one not found: an orange box with a question mark, to check.
    (reading.blank_cards || []).concat(reading.unfound_cards || []).forEach(function (b) {
      boxes.appendChild(svgEl('rect', {
        x: b[0], y: b[1], width: b[2] - b[0], height: b[3] - b[1], fill: 'none',
        stroke: '#e0a000', 'stroke-width': unit * 0.8, 'class': 'card-to-check'
      }));
      var q = svgEl('text', {
        x: (b[0] + b[2]) / 2, y: (b[1] + b[3]) / 2 + unit * 2, 'text-anchor': 'middle',
        'font-size': unit * 6, 'font-weight': 'bold', fill: '#e0a000'
      });
      q.textContent = '?';
      boxes.appendChild(q);
    });
    reading.symbols.forEach(function (s, i) {
      var c = correctionAt(attempt, i);
      var ignored = c && c.corrected_to === null;
      var unsure = s.unsure && !c;
      var colour = ignored ? '#888' : unsure ? '#e0a000' : '#2a5db0';
      var g = svgEl('g', { 'class': 'box', 'data-position': i });
      var b = s.box; // [x0, y0, x1, y1], photo pixels
      g.appendChild(svgEl('rect', {
        x: b[0], y: b[1], width: b[2] - b[0], height: b[3] - b[1], fill: 'transparent',
        stroke: colour, 'stroke-width': unit * 0.8,
        'stroke-dasharray': ignored ? unit + ' ' + unit : 'none'
      }));
      var r = unit * 3;
      g.appendChild(svgEl('circle', { cx: b[0], cy: b[1], r: r, fill: colour }));
      var t = svgEl('text', {
        x: b[0], y: b[1] + r * 0.35, 'text-anchor': 'middle', 'font-size': r * 1.1,
        'font-weight': 'bold', fill: '#fff'
      });
      t.textContent = String(i + 1);
      g.appendChild(t);
      g.addEventListener('click', function () { choose(i); });
      boxes.appendChild(g);
    });
  }

  function drawStrip(attempt) {
    var strip = $('strip');
    strip.innerHTML = '';
    var anyUnsure = false;
    attempt.reading.symbols.forEach(function (s, i) {
      var c = correctionAt(attempt, i);
      var symbol = c ? c.corrected_to : s.class;
      var li = document.createElement('li');
      li.setAttribute('data-position', i);
      var n = document.createElement('span');
      n.className = 'n';
      n.textContent = String(i + 1);
      li.appendChild(n);
      if (symbol === null) {
        li.className = 'ignored';
        li.title = W['web-ignored'];
        li.appendChild(document.createTextNode('–'));
      } else {
        li.insertAdjacentHTML('beforeend', setup.arrows[symbol]);
        li.title = setup.arrow_names[symbol];
        li.setAttribute('data-symbol', symbol);
        if (s.unsure && !c) { li.className = 'unsure'; anyUnsure = true; }
      }
      li.addEventListener('click', function () { choose(i); });
      strip.appendChild(li);
    });
    var note = anyUnsure ? W['web-unsure'] : W['web-tap-to-change'];
    if (attempt.reading.busy_table) { note = W['web-busy-table'] + ' ' + note; }
    if (attempt.reading.cards_touch) { note = W['web-cards-touch'] + ' ' + note; }
    if ((attempt.reading.blank_cards || []).length > 0) { note = W['web-card-without-arrow'] + ' ' + note; }
    if ((attempt.reading.unfound_cards || []).length > 0) { note = W['web-card-not-found'] + ' ' + note; }
    $('reading-note').textContent = note;
    return anyUnsure;
  }

  function busy(running) {
    $('run-robot').disabled = running;
    $('try-map').disabled = running;
    $('photo-input').disabled = running;
  }

  function show(attempt) {
    current = attempt;
    $('reading').hidden = false;
    $('photo-picture').src = attempt.photo;
    drawBoxes(attempt);
    drawStrip(attempt);
    $('verdict').hidden = true;
    busy(attempt.state === 'running');
    if (attempt.state === 'running') { follow(); }
    if (attempt.state === 'done' && attempt.task_check) { verdict(attempt.task_check); }
    if (attempt.state === 'stopped') { runSay(W['web-stopped']); }
    if (attempt.state === 'failed') { runSay(W['web-failed']); }
  }

  // --- Corrections -------------------------------------------------------------------------
  var chooser = $('chooser');
  var choosing = null;
  function choose(i) {
    if (!current || current.state === 'running') { return; }
    choosing = i;
    chooser.showModal();
  }
  Array.prototype.forEach.call(document.querySelectorAll('.choice'), function (button) {
    button.addEventListener('click', function () {
      var symbol = button.getAttribute('data-symbol') || null;
      chooser.close();
      post('/attempts/' + current.attempt + '/corrections', { position: choosing + 1, symbol: symbol })
        .then(function (r) { if (r.status === 200) { show(r.body); } });
    });
  });
  $('chooser-cancel').addEventListener('click', function () { chooser.close(); });

  // --- The map -----------------------------------------------------------------------------
  function energyBar(share) {
    var bar = $('energy-now');
    bar.hidden = false;
    bar.firstElementChild.style.width = Math.max(0, Math.min(100, share * 100)) + '%';
  }

  function highlight(step) {
    Array.prototype.forEach.call($('strip').children, function (li, i) {
      li.classList.toggle('now', i === step - 1);
      li.classList.toggle('done', i < step - 1);
    });
  }

  function unsureLeft() {
    return current.reading.symbols.some(function (s, i) {
      return s.unsure && !correctionAt(current, i);
    });
  }

  $('try-map').addEventListener('click', function () {
    if (!current) { return; }
    if (unsureLeft()) { runSay(W['web-check-first']); return; }
    fetch(api + '/attempts/' + current.attempt + '/preview')
      .then(function (r) { return r.json(); })
      .then(animate);
  });

  // The start and the goal, marked on the map picture.
  function places() {
    var svg = $('map-path');
    svg.innerHTML = '';
    if (!setup.map) { return svg; }
    var w = setup.map.size_cm[0], h = setup.map.size_cm[1];
    svg.setAttribute('viewBox', '0 0 ' + w + ' ' + h);
    var r = Math.max(w, h) / 28;
    if (setup.map.goal) {
      svg.appendChild(svgEl('circle', {
        cx: setup.map.goal[0], cy: h - setup.map.goal[1], r: r, fill: 'none',
        stroke: '#1e3cc8', 'stroke-width': r / 3, 'class': 'goal'
      }));
    }
    if (setup.map.start) {
      svg.appendChild(svgEl('circle', {
        cx: setup.map.start[0], cy: h - setup.map.start[1], r: r / 2.5, fill: '#14962a',
        'class': 'start'
      }));
    }
    return svg;
  }
  places();

  function animate(preview) {
    if (animation) { clearInterval(animation); }
    var svg = places();
    var w = preview.size_cm[0], h = preview.size_cm[1];
    svg.setAttribute('viewBox', '0 0 ' + w + ' ' + h);
    var line = svgEl('polyline', {
      fill: 'none', stroke: '#dc1414', 'stroke-width': Math.max(w, h) / 150,
      'stroke-linejoin': 'round', 'stroke-linecap': 'round', points: ''
    });
    svg.appendChild(line);
    var robot = svgEl('g', {});
    robot.appendChild(svgEl('circle', { r: Math.max(w, h) / 60, fill: '#1e3cc8' }));
    robot.appendChild(svgEl('line', {
      x1: 0, y1: 0, x2: Math.max(w, h) / 30, y2: 0, stroke: '#1e3cc8',
      'stroke-width': Math.max(w, h) / 200
    }));
    svg.appendChild(robot);
    var trace = preview.trace, ends = preview.step_ends;
    var points = [];
    var i = 0;
    document.getElementById('map').scrollIntoView({ behavior: 'smooth', block: 'center' });
    var perStep = 600;
    var stepOf = function (k) {
      for (var s = 0; s < ends.length; s++) { if (k <= ends[s]) { return s + 1; } }
      return ends.length;
    };
    var tick = Math.max(15, perStep * Math.max(1, ends.length) / Math.max(1, trace.length));
    animation = setInterval(function () {
      if (i >= trace.length) {
        clearInterval(animation);
        animation = null;
        highlight(0);
        var child = preview.verdict.child;
        if (child) { words(child, false); }
        return;
      }
      var p = trace[i];
      points.push(p[0] + ',' + (h - p[1]));
      line.setAttribute('points', points.join(' '));
      robot.setAttribute('transform',
        'translate(' + p[0] + ',' + (h - p[1]) + ') rotate(' + (-p[2]) + ')');
      energyBar(p[3] / preview.capacity);
      highlight(stepOf(i));
      i += 1;
    }, tick);
  }

  // --- The robot ---------------------------------------------------------------------------
  $('run-robot').addEventListener('click', function () {
    if (!current) { return; }
    if (unsureLeft()) { runSay(W['web-check-first']); return; }
    post('/attempts/' + current.attempt + '/run').then(function (r) {
      if (r.status === 202) {
        current.state = 'running';
        busy(true);
        $('verdict').hidden = true;
        follow();
      } else if (r.body.kind === 'no_robot') {
        runSay(W['web-no-robot']);
      } else if (r.body.kind === 'busy') {
        runSay(W['web-robot-busy']);
      } else {
        runSay(W['web-robot-offline']);
      }
    });
  });

  $('stop').addEventListener('click', function () {
    post('/stop');
    if (animation) { clearInterval(animation); animation = null; }
  });

  // The group's events: the run's steps, its end, the robot's link, the teacher's changes.
  function follow() {
    if (events) { return; }
    events = new EventSource(api + '/events');
    events.onmessage = function (m) {
      var e = JSON.parse(m.data);
      if (e.event === 'robot') {
        runSay(e.online ? '' : W['web-robot-offline']);
        return;
      }
      if (e.event === 'class') {
        if (!current || current.state !== 'running') { location.reload(); }
        return;
      }
      if (!current || (e.attempt !== undefined && e.attempt !== current.attempt)) { return; }
      if (e.event === 'step') {
        highlight(e.step);
        energyBar(e.energy);
        runSay(setup.step_words.replace('{step}', e.step).replace('{steps}', e.steps));
      } else if (e.event === 'ended') {
        highlight(0);
        runSay('');
        loadAttempt(current.attempt);
      } else if (e.event === 'reload') {
        loadAttempt(current.attempt);
      }
    };
  }

  // --- The verdict -------------------------------------------------------------------------
  function stars(check) {
    if (!check.passed) { return 0; }
    var gauge = check.child.gauge;
    if (!gauge) { return 3; }
    return gauge.best_share >= 0.95 ? 3 : gauge.best_share >= 0.75 ? 2 : 1;
  }

  function words(child, withStars, check) {
    var box = $('verdict');
    box.hidden = false;
    box.innerHTML = '';
    if (withStars) {
      var n = stars(check);
      if (n > 0) {
        var s = document.createElement('div');
        s.className = 'stars';
        s.setAttribute('aria-label', W['web-stars-' + n]);
        s.textContent = '★'.repeat(n) + '☆'.repeat(3 - n);
        box.appendChild(s);
      }
    }
    var h = document.createElement('div');
    h.className = 'headline';
    h.textContent = child.headline;
    box.appendChild(h);
    var p = document.createElement('p');
    p.textContent = child.sentences.join(' ');
    box.appendChild(p);
    box.scrollIntoView({ behavior: 'smooth', block: 'center' });
    return box;
  }

  function verdict(check) {
    var box = words(check.child, true, check);
    if (check.passed) {
      var next = document.createElement('button');
      next.className = 'big go';
      next.id = 'next-task';
      next.textContent = W['web-next-task'];
      next.addEventListener('click', function () {
        post('/next-task').then(function (r) {
          if (r.body.task === null) { runSay(W['web-all-tasks-done']); } else { location.reload(); }
        });
      });
      box.appendChild(next);
    }
  }

  // --- Back where the group was ------------------------------------------------------------
  follow();
  fetch(api).then(function (r) { return r.json(); }).then(function (g) {
    if (!g.last_attempt) { return; }
    fetch(api + '/attempts/' + g.last_attempt).then(function (r) { return r.json(); })
      .then(function (a) { if (a.task === setup.task) { show(a); } });
  });
})();
