// The teacher's board: STOP ALL without leaving the page, identify buttons, a confirmation
// before deleting the class, and the board kept live from the class's events.
(function () {
  'use strict';
  var setup = JSON.parse(document.getElementById('teacher-setup').textContent);
  function status(text) { document.getElementById('teacher-status').textContent = text; }

  var stopAll = document.getElementById('stop-all-form');
  stopAll.addEventListener('submit', function (e) {
    e.preventDefault();
    fetch('/api/teacher/stop-all', { method: 'POST' })
      .then(function (r) { return r.json(); })
      .then(function (j) {
        var n = j.stopped;
        status(setup.stopped[Math.min(n, setup.stopped.length - 1)].replace('{count}', n));
      });
  });

  Array.prototype.forEach.call(document.querySelectorAll('button.identify'), function (b) {
    b.addEventListener('click', function () {
      fetch('/api/teacher/robots/' + encodeURIComponent(b.getAttribute('data-robot')) +
        '/identify', { method: 'POST' });
    });
  });

  Array.prototype.forEach.call(document.querySelectorAll('form[data-confirm]'), function (f) {
    f.addEventListener('submit', function (e) {
      if (!window.confirm(f.getAttribute('data-confirm'))) { e.preventDefault(); }
    });
  });

  // Live: on any event, the board's rows are fetched again, unless a menu is being used.
  var pending = null;
  function refresh() {
    pending = null;
    var active = document.activeElement;
    if (active && active.tagName === 'SELECT') { pending = setTimeout(refresh, 1000); return; }
    fetch('/teacher').then(function (r) { return r.text(); }).then(function (html) {
      var doc = new DOMParser().parseFromString(html, 'text/html');
      var fresh = doc.querySelector('table.board tbody');
      var old = document.querySelector('table.board tbody');
      if (fresh && old) { old.innerHTML = fresh.innerHTML; }
      var robots = doc.querySelector('ul.robots');
      var oldRobots = document.querySelector('ul.robots');
      if (robots && oldRobots) { oldRobots.innerHTML = robots.innerHTML; }
      Array.prototype.forEach.call(document.querySelectorAll('button.identify'), function (b) {
        b.onclick = function () {
          fetch('/api/teacher/robots/' + encodeURIComponent(b.getAttribute('data-robot')) +
            '/identify', { method: 'POST' });
        };
      });
    });
  }
  var events = new EventSource('/api/teacher/events');
  events.onmessage = function () {
    if (!pending) { pending = setTimeout(refresh, 300); }
  };
})();
